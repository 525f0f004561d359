# yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
"""ContactSpectrum's estimate on OpenMP threads (module _nsd_kernels): the same to the last bit whatever their number.

Lattices of bodies with more than ContactSpectrum::parallelTerms terms (the threaded path: rows gathered, the sums
over the dofs in blocks of blockBodies bodies), perturbed normals, stiffnesses, dashpots, masses, lever arms and a
few immovable bodies; frictionless (3 dofs a body) and with tangential terms (6 dofs; some contacts without them: 1
term or 3), with principal frames. Several warm-started updates, the stiffest row seeded; the later sweeps over
the bodies in contact only (a lattice among free bodies); one process's own rows of a distributed scene; the
bound before the iteration. Against an independent eigenvalue (scipy's Lanczos on the assembled matrix), on
both paths.
"""
import math
import random

import numpy as np
import pytest
import scipy.sparse as sps
import scipy.sparse.linalg as spl

import _nsd_kernels as K

pytestmark = pytest.mark.yade_free

FIELDS = ("lambda", "dt", "residual", "gershgorin", "dtBound", "sweeps", "converged", "seeded", "coldStart",
          "threads", "bounds' gershgorin", "bounds' dtBound", "weighted gershgorin", "weighted dtBound", "boundSweeps")
PARALLEL_TERMS = 4096  # ContactSpectrum::parallelTerms
BLOCK_DOFS = {3: 3 * 1024, 6: 6 * 1024}  # ContactSpectrum::blockBodies bodies


def lattice(m, dofs, damping=True, seed=1, free=0):
    """m^3 bodies in contact with their lattice neighbours, then `free` bodies no contact touches."""
    rnd = random.Random(seed)
    idx = lambda i, j, k: (i * m + j) * m + k
    scale = []
    for b in range(m ** 3 + free):
        fixed = b % 97 == 0  # immovable: scale 0
        mass, inertia = rnd.uniform(0.5, 2.0), rnd.uniform(0.05, 0.2)
        scale += [0.0 if fixed else 1 / math.sqrt(mass)] * 3
        if dofs == 6:
            scale += [0.0 if fixed else 1 / math.sqrt(inertia * rnd.uniform(0.8, 1.2)) for _ in range(3)]
    contacts = []
    for i in range(m):
        for j in range(m):
            for k in range(m):
                for d in range(3):
                    q = [i, j, k]
                    q[d] += 1
                    if q[d] >= m:
                        continue
                    n = [rnd.gauss(0, 0.1) for _ in range(3)]
                    n[d] += 1
                    ln = math.sqrt(sum(x * x for x in n))
                    n = [x / ln for x in n]
                    r = rnd.uniform(0.4, 0.6)
                    kn = rnd.uniform(0.5, 5.0) * (20 if rnd.random() < 0.01 else 1)
                    ks = 0.0 if rnd.random() < 0.3 else 0.8 * kn
                    cn = rnd.uniform(0.0, 0.3) if damping else 0.0
                    cs = 0.0 if ks == 0 else 0.5 * cn
                    a1 = [r * x for x in n]
                    a2 = [-(1 - r) * x for x in n]
                    b1, b2 = idx(i, j, k), idx(*q)
                    if rnd.random() < 0.5:  # either body first
                        b1, b2, n, a1, a2 = b2, b1, [-x for x in n], a2, a1
                    contacts.append((b1, b2, n, kn, ks, cn, cs, a1, a2))
    rnd.shuffle(contacts)
    return scale, contacts


def frames_of(nb, every=5, seed=3):
    """A principal frame R^T (row-major) for every `every`-th body."""
    rnd = random.Random(seed)
    out = []
    for b in range(0, nb, every):
        q = np.array([rnd.gauss(0, 1) for _ in range(4)])
        w, x, y, z = q / np.linalg.norm(q)
        R = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                      [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                      [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])
        out.append((b, [float(v) for v in R.T.flatten()]))
    return out


def estimates(scale, dofs, contacts, threads, parts=1, updates=4, seed_above=1.05, tol=1e-3, **kw):
    return K.spectrumEstimates(scale, dofs, contacts, updates, 6, tol, 1e-2, seed_above, threads, parts, **kw)


def bits(ests):
    return [tuple(float(x).hex() if isinstance(x, float) else x for i, x in enumerate(e) if FIELDS[i] != "threads")
            for e in ests]


def assert_same(e1, other):
    b1, b = bits(e1), bits(other)
    names = [f for f in FIELDS if f != "threads"]
    diff = [(u, names[f]) for u in range(len(b1)) for f in range(len(names)) if b1[u][f] != b[u][f]]
    assert not diff, f"update {diff[0][0]}: {diff[0][1]} {b1[diff[0][0]]} vs {b[diff[0][0]]}"


@pytest.mark.parametrize("dofs", [3, 6])
def test_estimate_is_bit_identical_on_one_two_and_three_threads(dofs):
    scale, contacts = lattice(22, dofs)  # 10648 bodies, 30492 contacts: several blocks of dofs
    frames = frames_of(22 ** 3) if dofs == 6 else []
    e1 = estimates(scale, dofs, contacts, 1, frames=frames)
    e2 = estimates(scale, dofs, contacts, 2, frames=frames)
    e3 = estimates(scale, dofs, contacts, 3, parts=3, frames=frames)  # and the contacts split otherwise
    assert len(contacts) * (3 if dofs == 6 else 1) > 2 * PARALLEL_TERMS
    assert len(scale) > 3 * BLOCK_DOFS[dofs]
    assert [e[9] for e in e1] == [1] * 4
    assert [e[9] for e in e2] == [2] * 4  # the threaded path was taken
    assert [e[9] for e in e3] == [3] * 4
    assert e1[0][8] and not e1[1][8]  # cold, then warm starts
    assert any(e[7] for e in e1)  # the seeding path too
    assert all(e[0] > 0 and e[3] >= e[0] for e in e1)
    assert_same(e1, e2)
    assert_same(e1, e3)


@pytest.mark.parametrize("dofs", [3, 6])
def test_later_sweeps_over_the_bodies_in_contact_are_bit_identical_on_threads(dofs):
    # 4913 bodies in contact among 15000 free ones: the later sweeps read and write the bodies in contact only
    scale, contacts = lattice(17, dofs, free=15000)
    e1 = estimates(scale, dofs, contacts, 1, updates=3, tol=1e-9)  # (a tight tolerance: more than the first two sweeps)
    e2 = estimates(scale, dofs, contacts, 2, updates=3, parts=2, tol=1e-9)
    assert [e[9] for e in e2] == [2] * 3
    assert all(e[5] > 2 for e in e1)  # later sweeps were made
    assert any(e[14] == 3 for e in e1)  # and the weighted bound's (the threaded path's |B| sweeps compared too)
    assert_same(e1, e2)


def test_own_rows_of_a_distributed_scene_and_the_bound_first_are_bit_identical_on_threads():
    scale, contacts = lattice(20, 3)
    nb = 20 ** 3
    owned = [b % 20 < 11 for b in range(nb)]  # a slab of the lattice (and the copies of its neighbours)
    e1 = estimates(scale, 3, contacts, 1, owned=owned, boundsFirst=True)
    e2 = estimates(scale, 3, contacts, 2, owned=owned, boundsFirst=True)
    assert [e[9] for e in e2] == [2] * 4
    assert all(e[10] == e[3] and e[11] == e[4] for e in e1)  # bounds() gives the estimate's plain bound
    # weighted (3 sweeps of |B|) exactly where the iteration did not converge
    assert all(e[14] == (0 if e[6] else 3) for e in e1) and any(e[14] == 3 for e in e1)
    assert_same(e1, e2)
    full = estimates(scale, 3, contacts, 1)
    assert full[0][3] >= e1[0][3] and full[0][0] != e1[0][0]  # the own rows alone: another estimate


def test_small_scene_runs_serially():
    scale, contacts = lattice(6, 6)
    assert all(e[9] == 1 for e in estimates(scale, 6, contacts, 2))


def assembled(scale, dofs, contacts):
    """M^-1/2 K M^-1/2 assembled from the contacts' directions (tangents as ContactSpectrum's: any orthonormal pair)."""
    return assembled_pair(scale, dofs, contacts)["K"]


@pytest.mark.parametrize("dofs,m", [(3, 4), (3, 12), (6, 4), (6, 9)])
def test_estimate_against_an_independent_eigenvalue(dofs, m):
    """Undamped: the iteration converges on the top eigenvalue of M^-1/2 K M^-1/2 (scipy's Lanczos on the
    assembled matrix), serially (m = 4) and on threads (above parallelTerms), to the iteration's tolerance."""
    scale, contacts = lattice(m, dofs, damping=False)
    A = assembled(scale, dofs, contacts)
    top = spl.eigsh(A, k=1, which="LA", tol=1e-12)[0][0]
    tol = 1e-10
    est = K.spectrumEstimates(scale, dofs, contacts, 1, 20000, tol, 1e-6, 0.0, 2, 2)[0]
    threaded = len(contacts) * (3 if dofs == 6 else 1) >= PARALLEL_TERMS
    assert est[9] == (2 if threaded else 1)
    assert est[6]  # converged: h moved by at most tol between the last sweeps
    assert est[0] == pytest.approx(top, rel=1e-6)  # the quotient's error is second order in the vector's
    assert est[0] <= top * (1 + 1e-12)  # a Rayleigh quotient: from below
    assert est[3] >= top * (1 - 1e-12)  # Gershgorin: from above
    assert est[1] == pytest.approx(2 / math.sqrt(top), rel=1e-6)
    if threaded:  # one thread, the same path's sums: the same to the last bit
        assert_same([est], K.spectrumEstimates(scale, dofs, contacts, 1, 20000, tol, 1e-6, 0.0, 1, 3))


def assembled_pair(scale, dofs, contacts):
    """M^-1/2 K M^-1/2 and M^-1/2 C M^-1/2, and the sums of the same terms' magnitudes (|S w| |S w|^T per direction):
    what ContactSpectrum's certified bound reads, computed independently."""
    s = np.array(scale)
    n_dofs = len(s)
    out = {name: ([], [], []) for name in ("K", "C", "Kabs", "Cabs")}
    for b1, b2, n, kn, ks, cn, cs, a1, a2 in contacts:
        n = np.array(n)
        dirs = [(n, kn, cn)]
        if dofs == 6 and (ks > 0 or cs > 0):
            t = np.cross(n, [1, 0, 0] if abs(n[0]) < 0.9 else [0, 1, 0])
            t /= np.linalg.norm(t)
            dirs += [(t, ks, cs), (np.cross(n, t), ks, cs)]
        idx = [b1 * dofs + a for a in range(dofs)] + [b2 * dofs + a for a in range(dofs)]
        for e, k, c in dirs:
            w = list(e) + (list(np.cross(a1, e)) if dofs == 6 else [])
            w += list(-e) + (list(-np.cross(a2, e)) if dofs == 6 else [])
            sw = s[idx] * np.array(w)
            for name, coef, vec in (("K", k, sw), ("C", c, sw), ("Kabs", k, abs(sw)), ("Cabs", c, abs(sw))):
                r, cl, v = out[name]
                for p in range(len(idx)):
                    for q in range(len(idx)):
                        r.append(idx[p])
                        cl.append(idx[q])
                        v.append(coef * vec[p] * vec[q])
    return {name: sps.csr_matrix((v, (r, c)), shape=(n_dofs, n_dofs)) for name, (r, c, v) in out.items()}


@pytest.mark.parametrize("dofs,m", [(3, 4), (6, 4), (3, 12), (6, 9)])
def test_the_weighted_bound_is_certified_and_tighter_than_the_gershgorin_rows(dofs, m):
    """The certified bound of a damped lattice, serially (m = 4) and on threads: without sweeps (bounds()) the plain
    Gershgorin rows of the terms' magnitudes (numpy: the largest row sum, the smallest per-row root); the iteration's,
    weighted by sweeps of |B| (Collatz-Wielandt), bounds lambda_max(K~) (scipy's Lanczos) from above and keeps
    lambda_max(h^2 K~ + 2h C~) <= 4 at its step bound h, the leapfrog's limit - yet it is tighter than the plain rows,
    which it never exceeds."""
    scale, contacts = lattice(m, dofs)
    A = assembled_pair(scale, dofs, contacts)
    top = spl.eigsh(A["K"], k=1, which="LA", tol=1e-12)[0][0]
    # (a tolerance no two sweeps meet: the iteration does not converge, and weights its bound)
    est = K.spectrumEstimates(scale, dofs, contacts, 1, 2, 1e-15, 1e-15, 0.0, 2, 2, boundsFirst=True)[0]
    assert not est[6] and est[14] == 3
    lam, h = est[12], est[13]
    assert lam >= top * (1 - 1e-12)
    B = h * h * A["K"] + 2 * h * A["C"]
    assert spl.eigsh(B, k=1, which="LA", tol=1e-12)[0][0] <= 4 * (1 + 1e-12)
    rk = np.asarray(A["Kabs"].sum(axis=1)).ravel()
    rc = np.asarray(A["Cabs"].sum(axis=1)).ravel()
    rows = (rk > 0) | (rc > 0)
    plain_lam = rk.max()
    plain_h = min(4 / (c + math.sqrt(c * c + 4 * a)) for a, c in zip(rk[rows], rc[rows]))
    print(f"dofs {dofs}, m {m}: lambda bound / lambda_max {lam / top:.3f} (plain rows {plain_lam / top:.3f}); "
          f"step bound {h:.4g}, plain {plain_h:.4g}")
    assert est[3] == pytest.approx(plain_lam, rel=1e-12) and est[4] == pytest.approx(plain_h, rel=1e-12)
    assert lam <= plain_lam * (1 + 1e-12) and h >= plain_h * (1 - 1e-12)
    assert h > 1.02 * plain_h and lam < 0.98 * plain_lam


@pytest.mark.parametrize("dofs", [3, 6])
def test_the_weighted_bound_holds_on_disconnected_parts_and_blocked_dofs(dofs):
    """Two lattices that no contact joins, one 10^6 times softer than the other (its weights fall by about that much a
    sweep), and single blocked dofs of moving bodies (scale 0): the weighted bound still bounds lambda_max(K~) from
    above and keeps lambda_max(h^2 K~ + 2h C~) <= 4 at its step bound h (scipy), and is no looser than the plain rows."""
    stiff_scale, stiff = lattice(4, dofs, seed=5)
    soft_scale, soft = lattice(4, dofs, seed=6)
    nb = len(stiff_scale) // dofs
    soft = [(b1 + nb, b2 + nb, n, kn * 1e-6, ks * 1e-6, cn * 1e-3, cs * 1e-3, a1, a2)
            for b1, b2, n, kn, ks, cn, cs, a1, a2 in soft]
    scale = stiff_scale + soft_scale
    for i in range(1, len(scale), 7 * dofs + 1):  # a blocked dof here and there
        scale[i] = 0.0
    contacts = stiff + soft
    A = assembled_pair(scale, dofs, contacts)
    top = spl.eigsh(A["K"], k=1, which="LA", tol=1e-12)[0][0]
    est = K.spectrumEstimates(scale, dofs, contacts, 1, 2, 1e-15, 1e-15, 0.0, 1, 1)[0]
    assert est[14] == 3
    lam, h = est[12], est[13]
    assert lam >= top * (1 - 1e-12) and lam <= est[3] * (1 + 1e-12) and h >= est[4] * (1 - 1e-12)
    B = h * h * A["K"] + 2 * h * A["C"]
    assert spl.eigsh(B, k=1, which="LA", tol=1e-12)[0][0] <= 4 * (1 + 1e-12)
