"""Reading the tables of ``grains sweep`` (docs/sweep.md, "results.tsv and summary.tsv")."""

import os
import re

import numpy as np

from .errors import RunDirError

_INTEGER = re.compile(r"-?[0-9]+")
_TABLES = ("results", "summary")


def _column(cells):
    """A column as numpy: int64 if every cell is an integer literal, float64 if every
    cell is a number ('nan' included), else strings (ids, choices such as 'periodic')."""
    if cells and all(_INTEGER.fullmatch(c) for c in cells):
        values = [int(c) for c in cells]
        if all(-(1 << 63) <= v < (1 << 63) for v in values):
            return np.array(values, dtype=np.int64)
    try:
        return np.array([float(c) for c in cells], dtype=np.float64)
    except ValueError:
        return np.array(cells, dtype=str)


def read_tsv(path):
    """A sweep table as a dict of column name -> numpy array, in the file's column order."""
    try:
        if os.path.exists(path) and not os.path.isfile(path):  # a FIFO would block, a device never end
            raise RunDirError("'%s': not a regular file" % path)
        with open(path, "r", encoding="utf-8") as f:
            lines = f.read().splitlines()
    except MemoryError:
        raise RunDirError("'%s' is damaged: larger than fits in memory" % path) from None
    except FileNotFoundError:
        raise RunDirError("'%s': no such file" % path) from None
    except OSError as e:
        raise RunDirError("cannot read '%s': %s" % (path, e.strerror or e)) from None
    except UnicodeDecodeError:
        raise RunDirError("'%s' is damaged: not UTF-8 text" % path) from None
    if not lines:
        raise RunDirError("'%s' is damaged: empty (no header line)" % path)
    names = lines[0].split("\t")
    if len(set(names)) != len(names):
        raise RunDirError("'%s' is damaged: a column name appears twice in the header" % path)
    rows = [line.split("\t") for line in lines[1:]]
    for k, r in enumerate(rows):
        if len(r) != len(names):
            raise RunDirError("'%s' is damaged: line %d has %d columns, the header %d" % (path, k + 2, len(r), len(names)))
    return {name: _column([r[c] for r in rows]) for c, name in enumerate(names)}


def _pandas():
    try:
        import pandas
    except ImportError:
        return None
    return pandas


def load_sweep(sweep_dir, table="results", as_frame=None):
    """The table of the sweep in SWEEP_DIR: ``results`` (one row per finished run) or
    ``summary`` (mean and standard error over the replicas of each point).

    Returns a pandas DataFrame when pandas is importable (as_frame=None) or asked for
    (as_frame=True), else a dict of column name -> numpy array (int64 for integer
    columns, float64 for numbers with 'nan' for missing values, str for ids and
    choices). Each run's own files are in ``SWEEP_DIR/workspace/<id>/`` (``grains.load``).
    """
    if table not in _TABLES:
        raise ValueError("table must be one of %s, not %r" % (", ".join(_TABLES), table))
    path = os.fspath(sweep_dir)
    if isinstance(path, bytes):
        path = os.fsdecode(path)
    if not os.path.exists(path):
        raise RunDirError("'%s': no such directory" % path)
    if not os.path.isdir(path):
        raise RunDirError("'%s': not a directory" % path)
    file = os.path.join(path, table + ".tsv")
    if not os.path.exists(file):
        what = "a sweep directory" if os.path.isdir(os.path.join(path, "workspace")) else "not a sweep directory"
        raise RunDirError("'%s': no %s.tsv (%s; the tables are written when grains sweep ends)" % (path, table, what))
    columns = read_tsv(file)
    pandas = _pandas() if as_frame in (None, True) else None
    if as_frame is True and pandas is None:
        raise ImportError("load_sweep(as_frame=True) needs pandas (Debian: python3-pandas)")
    if pandas is not None:
        return pandas.DataFrame(columns)
    return columns
