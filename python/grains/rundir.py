"""Reading one run directory of ``grains run`` or ``grains model`` (README, "Outputs of grains run").

Everything is read when the run is loaded and the files are closed again; the arrays
are plain numpy arrays. What a run does not have (a ``grains model`` run has no rings,
profiles or snapshots; analysis.json exists only after ``grains analyze``) is ``None``
or empty, and listed in ``Run.missing``.
"""

import json
import math
import os
import re

import numpy as np

from .errors import RunDirError

RINGS = 5  # GRAINS_RINGS: concentric rings of width r_max/5 about the box centre


class Histogram:
    """An integer-count histogram of data.h5 (``velocity/histogram``, ``neighbours/n6r``, ...).

    ``counts[k]`` counts the values in ``[edges[k], edges[k+1])``; values below ``lo`` and
    at or above ``hi`` are in ``underflow`` and ``overflow``. ``n``, ``sum1``, ``sum2``,
    ``sum4`` are over every value entered (in range or not), so the moments do not
    depend on the binning (include/grains/histogram.h).
    """

    def __init__(self, counts, lo, hi, underflow, overflow, n, sum1, sum2, sum4, attrs=None):
        self.counts = counts
        self.lo = float(lo)
        self.hi = float(hi)
        self.nbins = int(counts.size)
        self.underflow = int(underflow)
        self.overflow = int(overflow)
        self.n = int(n)
        self.sum1 = float(sum1)
        self.sum2 = float(sum2)
        self.sum4 = float(sum4)
        self.attrs = dict(attrs or {})

    @property
    def width(self):
        """Bin width (hi - lo) / nbins."""
        return (self.hi - self.lo) / self.nbins

    @property
    def centres(self):
        """Bin centres lo + (k + 1/2) width, as grains computes them."""
        return self.lo + (np.arange(self.nbins) + 0.5) * self.width

    @property
    def edges(self):
        """The nbins + 1 bin edges (the last one is hi)."""
        e = self.lo + np.arange(self.nbins + 1) * self.width
        e[-1] = self.hi
        return e

    @property
    def in_range(self):
        """Values counted in the bins (n - underflow - overflow)."""
        return int(self.counts.sum(dtype=np.uint64))

    @property
    def mean(self):
        """<x> over every value entered."""
        return self.sum1 / self.n if self.n else 0.0

    @property
    def mean_square(self):
        """<x^2> over every value entered: for the velocity histogram the temperature of summary.json."""
        return self.sum2 / self.n if self.n else 0.0

    @property
    def sigma(self):
        """<x^2>^(1/2) (sigma_x for a velocity histogram)."""
        return math.sqrt(self.mean_square)

    @property
    def kurtosis(self):
        """<x^4>/<x^2>^2 (3 for a Gaussian)."""
        if not self.n or self.sum2 <= 0.0:
            return 0.0
        m2 = self.sum2 / self.n
        return (self.sum4 / self.n) / (m2 * m2)

    def __repr__(self):
        return "Histogram(nbins=%d, lo=%g, hi=%g, n=%d)" % (self.nbins, self.lo, self.hi, self.n)


class Ring:
    """One of the five concentric rings: summary.json's ``rings[k]`` and ``velocity/rings/k``."""

    def __init__(self, index, fields, histogram):
        self.index = index
        self.fields = dict(fields)
        self.histogram = histogram
        for key in ("r_min", "r_max", "disks", "density", "temperature", "sigma_x", "kurtosis_x"):
            setattr(self, key, self.fields.get(key))
        # counters of where events happen (integers in summary.json)
        self.collisions = self.fields.get("collisions")
        self.wall_heatings = self.fields.get("wall_heatings")

    def __repr__(self):
        return "Ring(%d, r=[%g, %g], disks=%g)" % (self.index, self.r_min or 0, self.r_max or 0, self.disks or 0)


class Profiles:
    """Radial profiles about the box centre (data.h5 ``profiles/``) in ``len(r_edges) - 1`` annuli."""

    def __init__(self, r_edges, density, v2, counts, observations):
        self.r_edges = r_edges
        self.density = density  # disks per unit area
        self.v2 = v2  # <v^2>(r)
        self.counts = counts  # mean disks per annulus per sample
        self.observations = observations  # disk positions counted per annulus, all samples (None in old files)

    @property
    def r_mid(self):
        return 0.5 * (self.r_edges[1:] + self.r_edges[:-1])


class Snapshots:
    """Recorded states (data.h5 ``snapshots/``): ``time`` [frames], ``x``, ``y``, ``vx``, ``vy`` [frames, n]."""

    def __init__(self, time, state, n):
        self.time = time
        frames = time.size
        blocks = state.reshape(frames, 4, n)
        self.x = blocks[:, 0, :]
        self.y = blocks[:, 1, :]
        self.vx = blocks[:, 2, :]
        self.vy = blocks[:, 3, :]

    def __len__(self):
        return int(self.time.size)


class Snapshot:
    """The final state (data.h5 ``snapshot/``): ``x``, ``y``, ``vx``, ``vy`` [n], its ``time`` and the disk ``radius``."""

    def __init__(self, x, y, vx, vy, time, radius):
        self.x, self.y, self.vx, self.vy = x, y, vx, vy
        self.time = time
        self.radius = radius


class Table:
    """A table ``grains analyze`` wrote (``DIR/NAME.tsv``): columns by name, numpy arrays.

    Column names are the leading names of the header (``u=v_x/sigma_x`` is ``u``,
    ``P(max=1)`` is ``P``); ``header`` keeps the header's own names.
    """

    def __init__(self, path, header, columns):
        self.path = path
        self.header = header
        self.columns = columns

    def __getitem__(self, name):
        return self.columns[name]

    def __contains__(self, name):
        return name in self.columns

    def keys(self):
        return self.columns.keys()

    def __len__(self):
        first = next(iter(self.columns.values()), None)
        return 0 if first is None else int(first.size)


_LEADING_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")


def read_table(path):
    """Read a ``grains analyze`` table (tab-separated, one header line starting with '#')."""
    lines = _read_text(path).splitlines()
    if not lines or not lines[0].startswith("#"):
        raise RunDirError("'%s' is damaged: no '#' header line" % path)
    header = lines[0][1:].strip().split("\t")
    names = []
    for h in header:
        m = _LEADING_NAME.match(h.strip())
        names.append(m.group(0) if m else h.strip())
    rows = [line.split("\t") for line in lines[1:] if line.strip()]
    for k, r in enumerate(rows):
        if len(r) != len(names):
            raise RunDirError("'%s' is damaged: line %d has %d columns, the header %d" % (path, k + 2, len(r), len(names)))
    columns = {}
    for c, name in enumerate(names):
        cells = [r[c] for r in rows]
        try:
            if all(re.fullmatch(r"-?[0-9]+", s) for s in cells) and cells:
                columns[name] = np.array([int(s) for s in cells], dtype=np.int64)
            else:
                columns[name] = np.array([float(s) for s in cells], dtype=np.float64)
        except ValueError:
            raise RunDirError("'%s' is damaged: column '%s' holds a value that is not a number" % (path, name)) from None
    return Table(path, header, columns)


def _read_text(path):
    """The whole text of a regular file (a FIFO or device would block or never end)."""
    try:
        if os.path.exists(path) and not os.path.isfile(path):
            raise RunDirError("'%s': not a regular file" % path)
        with open(path, "r", encoding="utf-8") as f:
            return f.read()
    except OSError as e:
        raise RunDirError("cannot read '%s': %s" % (path, e.strerror or e)) from None
    except UnicodeDecodeError:
        raise RunDirError("'%s' is damaged: not UTF-8 text" % path) from None
    except MemoryError:
        raise RunDirError("'%s' is damaged: larger than fits in memory" % path) from None


def _read_json(path, what):
    text = _read_text(path)
    try:
        doc = json.loads(text)
    except RecursionError:
        # nesting deeper than Python's stack: no file grains writes
        raise RunDirError("'%s' is damaged: %s is nested too deeply to be one of grains' files" % (path, what)) from None
    except ValueError as e:
        raise RunDirError("'%s' is damaged: %s is not one complete JSON object (%s)" % (path, what, e)) from None
    if not isinstance(doc, dict):
        raise RunDirError("'%s' is damaged: %s is not a JSON object" % (path, what))
    return doc


def _attr_value(v):
    if isinstance(v, bytes):
        return v.decode("utf-8", "replace")
    if isinstance(v, np.generic):
        return v.item()
    return v


class Run:
    """A finished run: the outputs of ``grains run`` (or ``grains model``) in one directory.

    Attributes: ``path``; ``summary`` (summary.json as a dict), ``parameters``, ``seed``,
    ``command``; ``attrs`` (data.h5's root attributes); ``velocity`` (Histogram of v_x and
    v_y pooled); ``rings`` (list of Ring); ``profiles`` (Profiles); ``n6r`` and
    ``largest_cluster`` (Histogram, bin k = k neighbours / disks); ``snapshots``
    (Snapshots) and ``final`` (Snapshot); ``timeseries`` (dict of arrays);
    ``analysis`` (analysis.json as a dict, or None); ``missing`` (datasets absent).
    """

    def __init__(self, path):
        self.path = path
        self.missing = []
        self.summary = {}
        self.parameters = {}
        self.seed = None
        self.command = None
        self.attrs = {}
        self.velocity = None
        self.rings = []
        self.profiles = None
        self.n6r = None
        self.largest_cluster = None
        self.snapshots = None
        self.final = None
        self.timeseries = {}
        self.analysis = None

    @property
    def n(self):
        """Number of disks (particles)."""
        return int(self.parameters["n"])

    def table(self, name):
        """A table of ``grains analyze`` by name: ``table("pdf")``, ``table("ring2_transform_folded")``, ..."""
        file = name if name.endswith(".tsv") else name + ".tsv"
        path = os.path.join(self.path, file)
        if not os.path.isfile(path):
            raise RunDirError("'%s': no table %s (run grains analyze on the run first)" % (self.path, file))
        return read_table(path)

    def __repr__(self):
        return "Run(%r, command=%r, seed=%r)" % (self.path, self.command, self.seed)


def _require_dir(path):
    if not os.path.exists(path):
        raise RunDirError("'%s': no such directory" % path)
    if not os.path.isdir(path):
        raise RunDirError("'%s': not a directory" % path)


def load(run_dir, snapshots=True):
    """Load the run in RUN_DIR (summary.json, data.h5 and, if there, analysis.json).

    snapshots=False skips ``snapshots/state`` (which can be large); ``final`` is read
    either way. Raises RunDirError for a missing, unfinished or damaged directory.
    """
    import h5py  # here, so that the error of a missing h5py names it

    path = os.fspath(run_dir)
    if isinstance(path, bytes):
        path = os.fsdecode(path)
    _require_dir(path)
    summary_path = os.path.join(path, "summary.json")
    data_path = os.path.join(path, "data.h5")
    if not os.path.exists(summary_path):
        if any(os.path.exists(os.path.join(path, "checkpoint-%d.h5" % k)) for k in (0, 1)):
            raise RunDirError("'%s': an interrupted run (checkpoints, no summary.json): continue it with "
                              "grains resume %s (or grains.resume)" % (path, path))
        raise RunDirError("'%s': not a finished grains run (no summary.json)" % path)
    if not os.path.isfile(summary_path):
        raise RunDirError("'%s': not a regular file" % summary_path)
    run = Run(path)
    run.summary = _read_json(summary_path, "summary.json")
    for key in ("command", "seed", "parameters"):
        if key not in run.summary:
            raise RunDirError("'%s' is damaged: no '%s'" % (summary_path, key))
    if not isinstance(run.summary["parameters"], dict):
        raise RunDirError("'%s' is damaged: 'parameters' is not an object" % summary_path)
    run.parameters = run.summary["parameters"]
    run.seed = run.summary["seed"]
    run.command = run.summary["command"]
    if not os.path.exists(data_path):
        raise RunDirError("'%s': no data.h5 beside summary.json (damaged run directory)" % path)
    if not os.path.isfile(data_path):
        raise RunDirError("'%s': not a regular file" % data_path)
    try:
        f = h5py.File(data_path, "r")
    except OSError as e:
        raise RunDirError("'%s' is damaged or not an HDF5 file (%s)" % (data_path, e)) from None
    try:
        with f:
            _read_data(run, f, data_path, snapshots)
    except (OSError, KeyError, ValueError, TypeError, OverflowError) as e:
        raise RunDirError("'%s' is damaged: %s" % (data_path, e)) from None
    except MemoryError:
        raise RunDirError("'%s' is damaged: it declares more data than fits in memory" % data_path) from None
    except RecursionError:
        raise RunDirError("'%s' is damaged: its groups are nested too deeply" % data_path) from None
    analysis_path = os.path.join(path, "analysis.json")
    if os.path.exists(analysis_path):
        run.analysis = _read_json(analysis_path, "analysis.json")
    return run


def _dataset(f, name, run):
    if name not in f:
        run.missing.append(name)
        return None
    obj = f[name]
    if not hasattr(obj, "shape"):
        raise ValueError("'%s' is not a dataset" % name)
    return obj


# deflate's largest ratio of data to its stream (RFC 1951: 258 bytes in a 1-bit symbol)
_DEFLATE_MAX_RATIO = 1032


def _stored(ds, name):
    """DS itself, once its declared size is borne out by the bytes the file stores (grains
    writes every dataset in full; those of at least 1 kB byte-shuffled and deflated, which
    may hold up to 1032 times their stored bytes): a dataset declared huge with nothing
    behind it, or stored under another filter, is refused before anything is allocated for
    it (the rule of grains analyze, docs/analysis.md)."""
    if not ds.size:
        return ds
    if ds.fletcher32 or ds.scaleoffset is not None or ds.compression not in (None, "gzip"):
        raise ValueError("'%s' is stored under a filter other than shuffle and deflate" % name)
    ratio = _DEFLATE_MAX_RATIO if ds.compression == "gzip" else 1
    if ds.id.get_storage_size() * ratio < ds.size * ds.dtype.itemsize:
        raise ValueError("'%s' declares %d values (shape %s) but the file holds fewer" % (name, ds.size, ds.shape))
    return ds


def _read_histogram(f, name, run, data_path):
    ds = _dataset(f, name, run)
    if ds is None:
        return None
    _stored(ds, name)
    counts = np.asarray(ds[()], dtype=np.uint64).reshape(-1)
    a = {k: _attr_value(v) for k, v in ds.attrs.items()}
    needed = ("lo", "hi", "nbins", "underflow", "overflow", "n", "sum1", "sum2", "sum4")
    absent = [k for k in needed if k not in a]
    if absent:
        raise ValueError("histogram '%s' has no attribute %s" % (name, ", ".join(absent)))
    if int(a["nbins"]) != counts.size or not (a["hi"] > a["lo"]):
        raise ValueError("histogram '%s': %d counts for nbins = %g, range [%g, %g]" %
                         (name, counts.size, a["nbins"], a["lo"], a["hi"]))
    h = Histogram(counts, a["lo"], a["hi"], a["underflow"], a["overflow"], a["n"], a["sum1"], a["sum2"], a["sum4"],
                  {k: v for k, v in a.items() if k not in needed})
    # every value entered is in exactly one bin, below or above (grains_histogram_add)
    if h.in_range + h.underflow + h.overflow != h.n:
        raise ValueError("histogram '%s': the bins, underflow and overflow hold %d values, n = %d" %
                         (name, h.in_range + h.underflow + h.overflow, h.n))
    return h


def _read_array(f, name, run, dtype=np.float64):
    ds = _dataset(f, name, run)
    if ds is None:
        return None
    return np.asarray(_stored(ds, name)[()], dtype=dtype)


def _read_data(run, f, data_path, with_snapshots):
    run.attrs = {k: _attr_value(v) for k, v in f.attrs.items()}
    if "seed" in run.attrs and str(run.attrs["seed"]) != str(run.seed):
        raise ValueError("its seed %s is not summary.json's %s: the files are of different runs" %
                         (run.attrs["seed"], run.seed))
    run.velocity = _read_histogram(f, "velocity/histogram", run, data_path)
    if "timeseries" in f:
        for key in f["timeseries"]:
            ds = f["timeseries"][key]
            if not hasattr(ds, "shape"):
                raise ValueError("'timeseries/%s' is not a dataset" % key)
            run.timeseries[key] = np.asarray(_stored(ds, "timeseries/" + key)[()])
    else:
        run.missing.append("timeseries")
    # rings: the histograms with summary.json's numbers of each ring
    ring_fields = run.summary.get("rings") or []
    if "velocity/rings" in f or ring_fields:
        for k in range(RINGS):
            hist = _read_histogram(f, "velocity/rings/%d" % k, run, data_path)
            fields = ring_fields[k] if k < len(ring_fields) and isinstance(ring_fields[k], dict) else {}
            run.rings.append(Ring(k, fields, hist))
    if "profiles" in f:
        edges = _read_array(f, "profiles/r_edges", run)
        density = _read_array(f, "profiles/density", run)
        v2 = _read_array(f, "profiles/v2", run)
        counts = _read_array(f, "profiles/counts", run)
        obs = _read_array(f, "profiles/observations", run)
        if edges is not None:
            nb = edges.size - 1
            for name, arr in (("density", density), ("v2", v2), ("counts", counts), ("observations", obs)):
                if arr is not None and arr.size != nb:
                    raise ValueError("profiles/%s has %d values for %d annuli" % (name, arr.size, nb))
        run.profiles = Profiles(edges, density, v2, counts, obs)
    else:
        run.missing.append("profiles")
    run.n6r = _read_histogram(f, "neighbours/n6r", run, data_path)
    run.largest_cluster = _read_histogram(f, "neighbours/largest_cluster", run, data_path)
    if "snapshot" in f:
        x = _read_array(f, "snapshot/x", run)
        y = _read_array(f, "snapshot/y", run)
        vx = _read_array(f, "snapshot/vx", run)
        vy = _read_array(f, "snapshot/vy", run)
        if x is not None and any(a is None or a.shape != x.shape for a in (y, vx, vy)):
            raise ValueError("snapshot/x, y, vx, vy differ in length")
        sa = f["snapshot/x"].attrs if "snapshot/x" in f else {}
        run.final = Snapshot(x, y, vx, vy, _attr_value(sa.get("time")), _attr_value(sa.get("radius")))
    else:
        run.missing.append("snapshot")
    if "snapshots" in f:
        time = _read_array(f, "snapshots/time", run)
        if with_snapshots and time is not None:
            state = _read_array(f, "snapshots/state", run)
            n = run.n
            if state is not None:
                if state.shape != (time.size, 4 * n):
                    raise ValueError("snapshots/state has shape %s, expected (%d, %d) for %d frames of n = %d" %
                                     (state.shape, time.size, 4 * n, time.size, n))
                run.snapshots = Snapshots(time, state, n)
    else:
        run.missing.append("snapshots")
