"""Running grains in-process through libgrains.so (include/grains/api.h) with ctypes.

The library is found, in this order (the first that exists is used):
  1. the path in the environment variable GRAINS_LIBRARY (then nothing else is tried);
  2. libgrains.so in the directory GRAINS_BUILD_DIR;
  3. the build/ directory of the source tree this package lies in (python/grains ->
     ../../build/libgrains.so), for the package used from its checkout;
  4. the lib directories of this interpreter's prefix (sys.prefix: a venv into which
     grains was installed with cmake --install build --prefix VENV);
  5. the libdir of `pkg-config --variable=libdir grains` (grains.pc of cmake --install);
  6. the lib directories next to the `grains` program on PATH (PREFIX/bin/grains ->
     PREFIX/lib/libgrains.so.0);
  7. the dynamic loader's cache (ctypes.util.find_library, e.g. /usr/local/lib after
     ldconfig).
Installed with cmake --install into /usr/local, /usr, ~/.local or a venv, it is found
with no environment variable.
"""

import ctypes
import ctypes.util
import numbers
import os
import shutil
import subprocess
import sys
import sysconfig
import threading

from .errors import LibraryError, BadInputError, run_error
from .rundir import load

API_VERSION = 1  # the GRAINS_API_VERSION this package needs (run, resume)
SWEEP_API_VERSION = 2  # the level that has grains_api_sweep
ERR_LEN = 1024
FORCE = 1  # GRAINS_API_FORCE
PROGRESS = 2  # GRAINS_API_PROGRESS

_lock = threading.Lock()  # one run at a time per process (grains/api.h)
_lib = None
_lib_path = None


SONAME = "libgrains.so.0"  # the installed library's name (SOVERSION: the project's major version)


def _lib_dirs(prefix):
    """The lib directories of an installation prefix, as GNUInstallDirs names them."""
    multiarch = sysconfig.get_config_var("MULTIARCH") or ""
    names = ["lib", "lib64"] + (["lib/" + multiarch] if multiarch else [])
    return [os.path.join(prefix, n) for n in names]


def _in_dirs(how, dirs):
    out = []
    for d in dirs:
        for name in (SONAME, "libgrains.so"):
            out.append((how, os.path.join(d, name)))
    return out


def _pkg_config_libdir():
    exe = shutil.which("pkg-config")
    if not exe:
        return None
    try:
        r = subprocess.run([exe, "--variable=libdir", "grains"], capture_output=True, text=True, timeout=20)
    except (OSError, subprocess.SubprocessError):
        return None
    return r.stdout.strip() if r.returncode == 0 and r.stdout.strip() else None


def library_candidates():
    """Where the library is looked for, in order: (how it was named, path)."""
    out = []
    env = os.environ.get("GRAINS_LIBRARY")
    if env:
        out.append(("GRAINS_LIBRARY", env))
        return out  # named explicitly: nothing else is tried
    build = os.environ.get("GRAINS_BUILD_DIR")
    if build:
        out.append(("GRAINS_BUILD_DIR", os.path.join(build, "libgrains.so")))
    here = os.path.dirname(os.path.abspath(__file__))
    out.append(("source tree", os.path.normpath(os.path.join(here, "..", "..", "build", "libgrains.so"))))
    out += _in_dirs("sys.prefix", _lib_dirs(sys.prefix))
    libdir = _pkg_config_libdir()
    if libdir:
        out += _in_dirs("pkg-config", [libdir])
    exe = shutil.which("grains")
    if exe:
        out += _in_dirs("grains on PATH", _lib_dirs(os.path.dirname(os.path.dirname(os.path.realpath(exe)))))
    found = ctypes.util.find_library("grains")
    if found:
        out.append(("loader cache", found))
    return out


def _open():
    global _lib, _lib_path
    if _lib is not None:
        return _lib
    tried = []
    for how, path in library_candidates():
        by_name = how == "loader cache"
        if not by_name and not os.path.exists(path):
            tried.append("%s (%s): no such file" % (path, how))
            continue
        try:
            # a path, never a name for the loader to search (but the cache's own name)
            lib = ctypes.CDLL(path if by_name else os.path.abspath(path))
        except OSError as e:
            raise LibraryError("cannot load %s (%s): %s" % (path, how, e)) from None
        try:
            lib.grains_api_version.restype = ctypes.c_int
            lib.grains_api_version.argtypes = []
            lib.grains_api_build.restype = ctypes.c_char_p
            lib.grains_api_build.argtypes = []
            lib.grains_api_run_flags.restype = ctypes.c_int
            lib.grains_api_run_flags.argtypes = [ctypes.c_char_p, ctypes.c_char_p, ctypes.c_uint, ctypes.c_char_p,
                                                 ctypes.c_size_t]
            lib.grains_api_resume.restype = ctypes.c_int
            lib.grains_api_resume.argtypes = [ctypes.c_char_p, ctypes.c_char_p, ctypes.c_size_t]
        except AttributeError as e:
            raise LibraryError("%s (%s) is not libgrains.so of the grains C API: %s" % (path, how, e)) from None
        level = lib.grains_api_version()
        if level < API_VERSION:
            raise LibraryError("%s (%s) has C API level %d, this package needs %d or later" %
                               (path, how, level, API_VERSION))
        try:
            lib.grains_api_sweep.restype = ctypes.c_int
            lib.grains_api_sweep.argtypes = [ctypes.c_char_p, ctypes.c_char_p, ctypes.c_char_p, ctypes.c_int,
                                             ctypes.c_uint, ctypes.c_char_p, ctypes.c_size_t]
        except AttributeError:
            pass  # a level-1 library: run and resume only
        _lib = lib
        _lib_path = path
        return lib
    raise LibraryError("libgrains.so not found: install grains (cmake --install build), build it (cmake --build "
                       "build) or set GRAINS_LIBRARY to its path; tried " + "; ".join(tried))


def library_path():
    """The path of the libgrains.so that is (or would be) used."""
    _open()
    return _lib_path


def api_version():
    """GRAINS_API_VERSION of the library loaded."""
    return _open().grains_api_version()


def build():
    """'grains VERSION (git REVISION)' of the library loaded."""
    return _open().grains_api_build().decode()


def _c_bytes(what, data):
    """DATA (bytes) for a char * argument of the C API: a NUL byte would end the C string
    there and silently drop the rest (the parameters after it, a path's tail), so refused."""
    if b"\0" in data:
        raise BadInputError("%s holds a NUL byte (the C library would read only what comes before it)" % what)
    return data


def _value_text(name, value):
    if isinstance(value, bool):
        raise BadInputError("parameter '%s': %r is not a number or a name (no booleans in grains)" % (name, value))
    if isinstance(value, numbers.Integral):
        text = str(int(value))
    elif isinstance(value, numbers.Real):
        text = repr(float(value))  # the shortest text that reads back as the same double
    elif isinstance(value, str):
        text = value
    else:
        raise BadInputError("parameter '%s': %r is not a number or a string" % (name, value))
    if any(c in text for c in "\n\r;#"):
        raise BadInputError("parameter '%s': the value %r holds a line break, ';' or '#'" % (name, text))
    return text


def _utf8(what, text):
    """TEXT as UTF-8 bytes for the C library; a str that is not Unicode text (lone
    surrogates, e.g. from os.fsdecode of undecodable bytes) is refused."""
    try:
        return text.encode("utf-8")
    except UnicodeEncodeError:
        raise BadInputError("%s: not valid Unicode text (a lone surrogate)" % what) from None


def _mapping(what, obj):
    """OBJ's items if it is a mapping (dict-like), else BadInputError."""
    if not hasattr(obj, "items"):
        raise BadInputError("%s must be a dict of name -> value or a string of `name = value` lines, not %s" %
                            (what, type(obj).__name__))
    return obj.items()


def _path(what, run_dir):
    """RUN_DIR (str, bytes or path-like) as str (for Python) and as bytes (for C)."""
    try:
        path = os.fspath(run_dir)
    except TypeError:
        raise BadInputError("%s must be a path (str, bytes or os.PathLike), not %s" %
                            (what, type(run_dir).__name__)) from None
    if isinstance(path, bytes):
        path = os.fsdecode(path)
    return path, _c_bytes("%s %r" % (what, path), os.fsencode(path))


def params_text(params):
    """The parameter string of grains_api_run: one `name = value` line per item."""
    if params is None:
        return ""
    if isinstance(params, str):
        return params
    lines = []
    for name, value in _mapping("the parameters", params):
        if not isinstance(name, str) or not name or any(c in name for c in "\n\r;#=[]"):
            raise BadInputError("parameter name %r is not a grains parameter name" % (name,))
        lines.append("%s = %s" % (name, _value_text(name, value)))
    return "\n".join(lines) + "\n"


def run(params, run_dir, force=False, progress=False, load_result=True):
    """``grains run --out RUN_DIR`` in this process, with the parameters of PARAMS (a dict
    name -> value, as ``grains run --help`` lists them, or a string of `name = value`
    lines). The same run to the byte as the command line with the same parameters.

    force: replace the run RUN_DIR holds. progress: the progress line on stderr when it
    is a terminal. Returns grains.load(RUN_DIR) (None with load_result=False).
    Raises BadInputError (nothing written), RunFailedError or RunInterruptedError
    (Ctrl-C: a checkpoint was written, continue with grains.resume) with grains' message.
    """
    text = _c_bytes("the parameters", _utf8("the parameters", params_text(params)))
    path, c_path = _path("the run folder's path", run_dir)
    flags = (FORCE if force else 0) | (PROGRESS if progress else 0)
    lib = _open()
    err = ctypes.create_string_buffer(ERR_LEN)
    with _lock:
        status = lib.grains_api_run_flags(text, c_path, flags, err, ERR_LEN)
    if status != 0:
        raise run_error(status, err.value.decode("utf-8", "replace"))
    return load(path) if load_result else None


def resume(run_dir, load_result=True):
    """``grains resume RUN_DIR``: continue an interrupted run from its newest usable checkpoint."""
    path, c_path = _path("the run folder's path", run_dir)
    lib = _open()
    err = ctypes.create_string_buffer(ERR_LEN)
    with _lock:
        status = lib.grains_api_resume(c_path, err, ERR_LEN)
    if status != 0:
        raise run_error(status, err.value.decode("utf-8", "replace"))
    return load(path) if load_result else None


def _spec_value(name, value):
    if isinstance(value, range):
        value = list(value)
    if isinstance(value, (list, tuple)):
        if not value:
            raise BadInputError("sweep parameter '%s': an empty list" % name)
        return ", ".join(_value_text(name, v) for v in value)
    return _value_text(name, value)


def spec_text(spec):
    """The SPEC text of a sweep (docs/sweep.md) from a dict: name -> value, or a list or
    tuple of values (the sweep's axes); `replicas`, `seed`, `command`, `analyze` are the
    sweep's own keys. A string is taken as SPEC text as it is."""
    if isinstance(spec, str):
        return spec
    lines = []
    for name, value in _mapping("the SPEC", spec):
        if not isinstance(name, str) or not name or any(c in name for c in "\n\r;#=[]"):
            raise BadInputError("sweep key %r is not a grains parameter name" % (name,))
        lines.append("%s = %s" % (name, _spec_value(name, value)))
    return "\n".join(lines) + "\n"


def sweep(spec, sweep_dir, jobs=None, progress=False, table="results", as_frame=None):
    """``grains sweep SPEC --out SWEEP_DIR`` through libgrains (grains_api_sweep): every
    point x replica of SPEC (a dict, e.g. ``{"eta": [0.4, 0.8], "replicas": 3, "n": 100}``,
    or SPEC text) run by JOBS local worker processes (default: all cores) into
    ``SWEEP_DIR/workspace/<id>/``; finished runs of an earlier call are reused.

    Returns the sweep's table (``results``: a row per run; ``summary``: mean and
    standard error per point) as a pandas DataFrame when pandas is importable, else
    (or with as_frame=False) a list of dicts, one per row. Raises BadInputError (a bad
    SPEC or dir: nothing written) or RunFailedError (some runs failed; the others are
    completed) with grains' message."""
    from .sweep import load_sweep

    # every string bound for C checked as grains.run's are: a NUL would cut it there
    text = _c_bytes("the SPEC", _utf8("the SPEC", spec_text(spec)))
    path, c_path = _path("the sweep folder's path", sweep_dir)
    from .sweep import _TABLES

    if table not in _TABLES:  # before anything runs
        raise BadInputError("table must be one of %s, not %r" % (", ".join(_TABLES), table))
    if jobs is None:
        jobs = 0
    if isinstance(jobs, bool) or not isinstance(jobs, numbers.Integral) or not 0 <= jobs <= 4096:
        raise BadInputError("jobs: %r is not a whole number of processes in [1, 4096] (0 or None: all cores)" %
                            (jobs,))
    lib = _open()
    if lib.grains_api_version() < SWEEP_API_VERSION or not hasattr(lib, "grains_api_sweep"):
        raise LibraryError("%s has C API level %d; grains.sweep needs %d or later" %
                           (_lib_path, lib.grains_api_version(), SWEEP_API_VERSION))
    err = ctypes.create_string_buffer(ERR_LEN)
    with _lock:
        status = lib.grains_api_sweep(text, b"spec", c_path, int(jobs), PROGRESS if progress else 0, err, ERR_LEN)
    if status != 0:
        raise run_error(status, err.value.decode("utf-8", "replace"))
    columns = load_sweep(path, table=table, as_frame=as_frame)
    if isinstance(columns, dict):  # no pandas (or as_frame=False): a list of rows
        names = list(columns)
        rows = len(columns[names[0]]) if names else 0
        return [{name: columns[name][k].item() for name in names} for k in range(rows)]
    return columns
