# yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
"""Benchmark output: CSV files with fixed columns, progress lines with ETA, yade-batch job tables, merging,
and summary.md. Pure Python (no yade import), so it also serves outside YADE.

Conventions shared by the benchmark suite, the stability matrix and the accuracy
study: one CSV per benchmark, its columns fixed by a tuple declared next to the code that
fills it (write_csv refuses a row with other keys), floats written with repr precision, NaN as 'nan'.
"""
import csv
import gzip
import io
import math
import os
import sys
import time


# ---------------------------------------------------------------------------------------------------
# progress

class Progress:
    """Prints 'label: case i/n, elapsed, ETA' lines for a loop over n cases of roughly similar cost
    (weights give the relative costs when known, e.g. the number of spheres); n=None: a loop of unknown
    length ('case i', elapsed, no ETA)."""

    def __init__(self, label, n, weights=None, stream=None):
        self.label = label
        if n is None:
            self.n, self.weights, self.total = None, None, None
            self.done_weight, self.i, self.t0, self.stream = 0.0, 0, time.time(), stream or sys.stdout
            return
        self.n = int(n)
        self.weights = list(weights) if weights is not None else [1.0] * self.n
        if len(self.weights) != self.n:
            raise ValueError(f"weights must have n={self.n} entries, got {len(self.weights)}")
        self.total = float(sum(self.weights)) or 1.0
        self.done_weight = 0.0
        self.i = 0
        self.t0 = time.time()
        self.stream = stream or sys.stdout

    def start(self, what):
        """Announce case i+1 (call before running it)."""
        elapsed = time.time() - self.t0
        if self.n is None:
            print(f"[{self.label}] case {self.i + 1}: {what}  (elapsed {fmt_seconds(elapsed)})", file=self.stream, flush=True)
            return
        eta = elapsed * (self.total - self.done_weight) / self.done_weight if self.done_weight > 0 else math.nan
        eta_s = "?" if not math.isfinite(eta) else fmt_seconds(eta)
        print(f"[{self.label}] case {self.i + 1}/{self.n}: {what}  (elapsed {fmt_seconds(elapsed)}, ETA {eta_s})",
              file=self.stream, flush=True)

    def done(self):
        if self.n is None:
            self.i += 1
            return
        self.done_weight += self.weights[self.i]
        self.i += 1

    def elapsed(self):
        return time.time() - self.t0


def fmt_seconds(s):
    s = float(s)
    if s < 60:
        return f"{s:.0f} s"
    if s < 3600:
        return f"{s / 60:.1f} min"
    return f"{s / 3600:.2f} h"


# ---------------------------------------------------------------------------------------------------
# CSV

def _cell(v):
    if isinstance(v, float):
        return "nan" if math.isnan(v) else repr(v)
    return "" if v is None else str(v)


def _text(path, mode):
    """The file as text; a path ending in .gz gzip-compressed, written without a time stamp (the same rows, the same
    bytes)."""
    if not os.fspath(path).endswith(".gz"):
        return open(path, mode, newline="")
    return io.TextIOWrapper(gzip.GzipFile(path, mode + "b", mtime=0), newline="")


def write_csv(path, columns, rows):
    """Write rows (dicts) with exactly `columns` (ValueError naming the missing or extra keys); gzip-compressed if
    the path ends in .gz."""
    columns = list(columns)
    for r in rows:
        missing, extra = set(columns) - set(r), set(r) - set(columns)
        if missing or extra:
            raise ValueError(f"{os.path.basename(path)}: row keys differ from the columns: missing {sorted(missing)},"
                             f" extra {sorted(extra)}")
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    with _text(path, "w") as f:
        w = csv.writer(f)
        w.writerow(columns)
        for r in rows:
            w.writerow([_cell(r[c]) for c in columns])


def _parse(v):
    try:
        return int(v)
    except ValueError:
        pass
    try:
        return float(v)
    except ValueError:
        return v


def read_csv(path):
    """(columns, rows): rows as dicts with numbers parsed (int, then float; 'nan' -> nan; others str); a path ending
    in .gz is read decompressed."""
    with _text(path, "r") as f:
        r = csv.reader(f)
        columns = next(r)
        rows = [dict(zip(columns, map(_parse, line))) for line in r if line]
    return columns, rows


def merge_csvs(paths, out):
    """Concatenate CSVs with the same columns into `out`; returns the number of rows. ValueError if the
    columns differ."""
    columns, rows = None, []
    for p in paths:
        c, r = read_csv(p)
        if columns is None:
            columns = c
        elif c != columns:
            raise ValueError(f"{p}: columns {c} differ from {columns}")
        rows += r
    if columns is None:
        raise ValueError("nothing to merge")
    write_csv(out, columns, rows)
    return len(rows)


def merge_dirs(src_dirs, out_dir, names):
    """Merge the CSVs `names` (e.g. 'policies.csv') found in src_dirs into out_dir; returns {name: rows}."""
    found = {}
    for name in names:
        paths = [os.path.join(d, name) for d in src_dirs if os.path.isfile(os.path.join(d, name))]
        if paths:
            found[name] = merge_csvs(paths, os.path.join(out_dir, name))
    return found


# ---------------------------------------------------------------------------------------------------
# yade-batch job tables

def table_value(v):
    """A value as yade.utils.readParamsFromTable reads it back (it eval()s every cell): strings quoted."""
    s = repr(v) if isinstance(v, str) else repr(float(v)) if isinstance(v, float) else str(v)
    if any(ch.isspace() for ch in s):
        raise ValueError(f"table value must be without spaces, got {s!r}")
    return s


def write_table(path, jobs, columns):
    """A yade-batch parameter table: a header line of `columns`, one line per job (dicts). The first column
    must be 'description' (yade-batch names the jobs' logs after it; written unquoted, the others as
    table_value)."""
    if columns[0] != "description":
        raise ValueError("the first column of a yade-batch table must be 'description'")
    with open(path, "w") as f:
        f.write(" ".join(columns) + "\n")
        for j in jobs:
            d = str(j["description"])
            if not d or any(ch.isspace() for ch in d):
                raise ValueError(f"description must be non-empty and without spaces, got {d!r}")
            f.write(" ".join([d] + [table_value(j[c]) for c in columns[1:]]) + "\n")


def job_parameters(defaults):
    """Inside a yade-batch job (YADE_BATCH set): the table line's parameters, read by
    yade.utils.readParamsFromTable with the given defaults for columns the table lacks, as a dict;
    None when not run by yade-batch."""
    if not os.environ.get("YADE_BATCH"):
        return None
    from yade import utils
    utils.readParamsFromTable(noTableOk=True, **defaults)
    from yade.params import table
    return {k: getattr(table, k) for k in defaults}


# ---------------------------------------------------------------------------------------------------
# markdown

def md_table(columns, rows, fmt=None):
    """A markdown table of rows (dicts) over columns; fmt: {column: format spec or callable}."""
    fmt = fmt or {}

    def cell(c, v):
        f = fmt.get(c)
        if callable(f):
            return f(v)
        if isinstance(v, float):
            if math.isnan(v):
                return "–"
            return format(v, f or ".3g")
        return str(v)

    lines = ["| " + " | ".join(columns) + " |", "|" + "---|" * len(columns)]
    lines += ["| " + " | ".join(cell(c, r.get(c, "")) for c in columns) + " |" for r in rows]
    return "\n".join(lines)


class Summary:
    """summary.md built section by section: add(title, text, table=None, image=None)."""

    def __init__(self, title):
        self.parts = [f"# {title}\n"]

    def add(self, title, text, table=None, image=None):
        self.parts.append(f"## {title}\n\n{text}\n")
        if image:
            self.parts.append(f"![{title}]({image})\n")
        if table:
            self.parts.append(table + "\n")

    def write(self, path):
        with open(path, "w") as f:
            f.write("\n".join(self.parts))
