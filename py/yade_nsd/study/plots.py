# yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
"""Plots of the benchmark suite (matplotlib, Agg backend, small PNGs). Each takes rows as written to the
CSVs (report.read_csv) and a file name, so that a merged CSV is plotted the same way."""
import math

import numpy as np

from ..verdict import ENERGY_GAIN, STABLE, UNSTABLE

DPI = 72
# verdict styles (yade_nsd.verdict): a red x only for unstable, an open black diamond for energy_gain
UNSTABLE_STYLE = dict(marker="x", color="C3", ms=7, mew=2, ls="none")
ENERGY_GAIN_STYLE = dict(marker="D", color="k", mfc="none", ms=6, mew=1.5, ls="none")
CELL_COLOURS = {STABLE: "#8fd18f", ENERGY_GAIN: "#f5c26b", UNSTABLE: "#f08080"}


def _plt():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def _finite(v):
    return isinstance(v, (int, float)) and math.isfinite(v)


def critical_curves(rows, path, x="N", title="1-D column"):
    """dt vs x (log-log), one panel per E: measured limit (points, one marker per en), exact linearised
    limit, depth criterion with its N^(-1/6) law, Rayleigh time, GSTS's and DepthTimeStepper's steps."""
    plt = _plt()
    Es = sorted({r["E"] for r in rows})
    fig, axes = plt.subplots(1, len(Es), figsize=(4.2 * len(Es), 3.6), squeeze=False)
    markers = {0.1: "v", 0.5: "o", 1.0: "^"}
    for ax, E in zip(axes[0], Es):
        sub = sorted((r for r in rows if r["E"] == E), key=lambda r: r[x])
        xs = sorted({r[x] for r in sub})
        for en in sorted({r["en"] for r in sub}):
            s = [r for r in sub if r["en"] == en]
            ax.plot([r[x] for r in s], [r["dt_limit"] for r in s], markers.get(en, "s"), color="k", mfc="none",
                    label=f"measured limit, en={en:g}")
            ax.plot([r[x] for r in s], [r["dt_exact"] for r in s], "-", color="C0", lw=1, alpha=0.7,
                    label="exact (linearised)" if en == sorted({r["en"] for r in sub})[0] else None)
            ax.plot([r[x] for r in s], [r["dt_depthstepper"] for r in s], "--", color="C2", lw=1,
                    label="DepthTimeStepper" if en == sorted({r["en"] for r in sub})[0] else None)
            ax.plot([r[x] for r in s], [r["dt_gsts"] for r in s], ":", color="C3", lw=1.2,
                    label="GSTS" if en == sorted({r["en"] for r in sub})[0] else None)
        first = {v: next(r for r in sub if r[x] == v) for v in xs}
        ax.plot(xs, [first[v]["dt_depth"] for v in xs], "-", color="C1", lw=2, alpha=0.6, label=r"depth $\sqrt{m/k_N}$")
        if len(xs) > 1:  # the N^(-1/6) law through the measured limit of the largest en at the smallest x
            top = max((r for r in sub if r[x] == xs[0]), key=lambda r: r["en"])
            ax.plot(xs, [1.08 * top["dt_limit"] * (v / xs[0]) ** (-1 / 6) for v in xs], color="k", lw=0.8, ls="-.",
                    label=r"$\propto N^{-1/6}$ (x1.08)")
        ax.axhline(first[xs[0]]["dt_rayleigh"], color="C4", lw=1.2, label="Rayleigh $T_R$")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel(x)
        ax.set_ylabel("dt [s]")
        ax.set_title(f"{title}, E={E:g} Pa", fontsize=9)
        ax.grid(True, which="both", alpha=0.2)
    axes[0][0].legend(fontsize=6, loc="lower left")
    fig.tight_layout()
    fig.savefig(path, dpi=DPI)
    plt.close(fig)


def policy_steps(rows, path):
    """Steps to rest per policy (bars) for each scene; an unstable run is a red x at the bottom, an energy_gain
    run an open black diamond at its steps to rest (at the bottom if it did not come to rest)."""
    plt = _plt()
    scenes = []
    for r in rows:
        key = (r["scene"], r["law"], r["N"], r["en"])
        if key not in scenes:
            scenes.append(key)
    pols = []
    for r in rows:
        if r["policy"] not in pols:
            pols.append(r["policy"])
    fig, ax = plt.subplots(figsize=(max(6, 0.9 * len(pols) + 2), 3.8))
    w = 0.8 / max(1, len(scenes))
    seen = set()

    def once(v, text):  # one legend entry per verdict
        if v in seen:
            return None
        seen.add(v)
        return text
    for j, sc in enumerate(scenes):
        for i, p in enumerate(pols):
            r = next((r for r in rows if (r["scene"], r["law"], r["N"], r["en"]) == sc and r["policy"] == p), None)
            if r is None:
                continue
            xpos = i + (j - (len(scenes) - 1) / 2) * w
            if r["verdict"] == ENERGY_GAIN:
                ax.plot(xpos, r["steps_to_rest"] if _finite(r["steps_to_rest"]) else 1, **ENERGY_GAIN_STYLE,
                        label=once(ENERGY_GAIN, "energy_gain (drift above the allowance, step below the limit)"))
            elif r["verdict"] == UNSTABLE:
                ax.plot(xpos, 1, **UNSTABLE_STYLE, label=once(UNSTABLE, "unstable"))
            elif r["verdict"] != STABLE:  # a verdict this module does not know: named in the legend
                ax.plot(xpos, 1, "+", color="0.4", ms=7, mew=2, label=once(r["verdict"], str(r["verdict"])))
            elif _finite(r["steps_to_rest"]):
                ax.bar(xpos, r["steps_to_rest"], width=w, color=f"C{j % 10}",
                       label=f"{sc[0]} {sc[1]} N={sc[2]} en={sc[3]:g}" if i == next(
                           k for k, q in enumerate(pols) if any((s["scene"], s["law"], s["N"], s["en"]) == sc and s["policy"] == q
                                                               and s["verdict"] == STABLE and _finite(s["steps_to_rest"])
                                                               for s in rows)) else None)
            else:
                ax.plot(xpos, 1, "o", mfc="none", color=f"C{j % 10}", ms=5)
    ax.set_yscale("log")
    ax.set_xticks(range(len(pols)))
    ax.set_xticklabels(pols, rotation=45, ha="right", fontsize=7)
    ax.set_ylabel("steps to rest")
    ax.set_ylim(bottom=0.7)
    ax.set_title("steps to rest per policy (x: unstable, diamond: energy_gain, o: not at rest)", fontsize=9)
    ax.legend(fontsize=6)
    fig.tight_layout()
    fig.savefig(path, dpi=DPI)
    plt.close(fig)


def criteria_map(map_rows, measured_rows, path):
    """dt_depth / T_R over (N, E) from the formulas, the crossing line N*(E) (ratio 1), and the measured
    limits of the 1-D curves as points (colour: measured limit / T_R)."""
    plt = _plt()
    Es = sorted({r["E"] for r in map_rows})
    Ns = sorted({r["N"] for r in map_rows})
    Z = np.array([[next(r["depth_over_rayleigh"] for r in map_rows if r["E"] == E and r["N"] == N) for N in Ns] for E in Es])
    fig, ax = plt.subplots(figsize=(5.5, 3.8))
    cs = ax.contourf(Ns, Es, Z, levels=np.linspace(0.3, 2.5, 12), cmap="viridis", extend="both")
    fig.colorbar(cs, ax=ax, label=r"$dt_{depth}/T_R$")
    Ed = np.logspace(math.log10(min(Es)), math.log10(max(Es)), 30)
    nstar = [next(r["N_star"] for r in map_rows if r["E"] == Es[0]) * E / Es[0] for E in Ed]
    ax.plot(nstar, Ed, "w--", lw=1.5, label=r"$N^*(E)$: $dt_{depth} = T_R$")
    if measured_rows:
        sc = ax.scatter([r["N"] for r in measured_rows], [r["E"] for r in measured_rows],
                        c=[r["dt_limit"] / r["dt_rayleigh"] for r in measured_rows], cmap="viridis", vmin=0.3, vmax=2.5,
                        edgecolors="r", s=30, label=r"measured limit (colour: $dt_{limit}/T_R$)")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlim(min(Ns) / 1.3, max(Ns) * 1.3)
    ax.set_ylim(min(Es) / 1.3, max(Es) * 1.3)
    ax.set_xlabel("N (spheres above the bottom contact)")
    ax.set_ylabel("E [Pa]")
    ax.legend(fontsize=6, loc="upper center", bbox_to_anchor=(0.5, -0.18), ncol=2)
    ax.set_title("criteria map: depth criterion vs Rayleigh", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=DPI)
    plt.close(fig)


def stability_matrix(rows, path, policies=None):
    """The stability matrix as a coloured table: a row per (case, law), a column per policy; green stable,
    orange energy_gain, red unstable; the text is the largest step over the exact limit where it was
    computable, '–' where not."""
    plt = _plt()
    pairs = []
    for r in rows:
        if (r["case"], r["law"]) not in pairs:
            pairs.append((r["case"], r["law"]))
    policies = list(policies or dict.fromkeys(r["policy"] for r in rows))
    cell = {(r["case"], r["law"], r["policy"]): r for r in rows}
    fig, ax = plt.subplots(figsize=(1.2 * len(policies) + 2.2, 0.32 * len(pairs) + 1.0))
    for i, (c, l) in enumerate(pairs):
        for j, p in enumerate(policies):
            r = cell.get((c, l, p))
            if r is None:
                continue
            color = CELL_COLOURS.get(r["verdict"], "#c8c8c8")  # grey: a verdict this module does not know
            ax.add_patch(plt.Rectangle((j, i), 1, 1, color=color, ec="white"))
            v = r["dt_over_limit"]
            ax.text(j + 0.5, i + 0.5, f"{v:.2f}" if _finite(v) else "–", ha="center", va="center", fontsize=7)
    ax.set_xlim(0, len(policies))
    ax.set_ylim(len(pairs), 0)
    ax.set_xticks([j + 0.5 for j in range(len(policies))])
    ax.set_xticklabels(policies, fontsize=7, rotation=30, ha="right")
    ax.set_yticks([i + 0.5 for i in range(len(pairs))])
    ax.set_yticklabels([f"{c} / {l}" for c, l in pairs], fontsize=7)
    ax.set_title("stability matrix: green stable, orange energy_gain, red unstable; numbers: largest dt / exact limit",
                 fontsize=8)
    ax.tick_params(length=0)
    fig.tight_layout()
    fig.savefig(path, dpi=DPI)
    plt.close(fig)


def collision_errors(rows, path):
    """Worst and mean relative restitution error against steps per contact (log-log), one line per en,
    DepthTimeStepper's collisions as stars."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(7.4, 4.0))
    fixed = [r for r in rows if r["policy"].startswith("fixed")]
    keys = sorted({(r["en"], r["xi"]) for r in fixed})
    starred = False
    for i, (en, xi) in enumerate(keys):
        s = sorted((r for r in fixed if r["en"] == en and r["xi"] == xi and r["pair"] == fixed[0]["pair"]
                    and r["v"] == fixed[0]["v"]), key=lambda r: r["steps_per_contact"])
        n = [r["steps_per_contact"] for r in s]
        ax.plot(n, [max(r["e_err_worst"], 1e-8) for r in s], "-o", ms=3, color=f"C{i}", label=f"en={en:g}, xi={xi:g}: worst phase")
        ax.plot(n, [max(r["e_err_mean"], 1e-8) for r in s], ":", color=f"C{i}", label="mean" if i == 0 else None)
        for r in rows:
            if r["policy"] == "depth" and r["en"] == en and r["xi"] == xi:
                ax.plot([r["steps_per_contact"]], [max(r["e_err_worst"], 1e-8)], "*", ms=9, color=f"C{i}",
                        label=None if starred else "DepthTimeStepper (default), worst phase")
                starred = True
    ns = np.array([3, 300.0])
    ax.plot(ns, 1.0 / ns, "k--", lw=0.8, label=r"$1/n$")
    ax.plot(ns, 1.0 / ns**2, "k-.", lw=0.8, label=r"$1/n^2$")
    ax.axvline(2.0 * 1.05, color="grey", lw=0.8)
    ax.text(2.2, 2e-7, "peak-stiffness\nstability limit", fontsize=6)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("steps per contact n = t_c / dt")
    ax.set_ylabel("|e - en| / en")
    ax.set_title("binary collisions: restitution error over 20+ onset phases", fontsize=9)
    ax.grid(True, which="both", alpha=0.2)
    ax.legend(fontsize=5.5, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    fig.tight_layout()
    fig.savefig(path, dpi=DPI)
    plt.close(fig)
