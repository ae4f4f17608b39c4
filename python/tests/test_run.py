"""grains.run through libgrains.so: the command line's run to the bit, grains' own
messages as exceptions, nothing written on bad input, Ctrl-C giving a checkpoint."""

import json
import os
import signal
import threading
import time

import h5py
import numpy as np
import pytest

import grains
from conftest import run_cli, sets

PARAMS = {"n": 60, "phi": 0.05, "eta": 0.7, "box": "circle", "drive": "wall", "measure": 40, "seed": 21,
          "snapshot_every": 0.5, "max_snapshots": 4}
WALL_CLOCK = ("wall_seconds", "events_per_second", "collisions_per_second")


def datasets(path):
    out = {}
    with h5py.File(path, "r") as f:
        f.visititems(lambda name, obj: out.__setitem__(name, obj[()]) if hasattr(obj, "shape") else None)
    return out


def test_run_is_the_cli_run_to_the_bit(library, cli, tmp_path):
    py_dir, cli_dir = str(tmp_path / "py"), str(tmp_path / "cli")
    run = grains.run(PARAMS, py_dir)
    run_cli(cli, "run", "--quiet", *sets("%s=%s" % kv for kv in PARAMS.items()), "--out", cli_dir)
    assert isinstance(run, grains.Run) and run.seed == 21
    a, b = datasets(os.path.join(py_dir, "data.h5")), datasets(os.path.join(cli_dir, "data.h5"))
    assert set(a) == set(b) and "snapshots/state" in a
    for name in a:
        assert a[name].dtype == b[name].dtype
        # bit-identical: the bytes of the arrays, not just equal values
        assert a[name].tobytes() == b[name].tobytes(), name
    with open(os.path.join(py_dir, "data.h5"), "rb") as fa, open(os.path.join(cli_dir, "data.h5"), "rb") as fb:
        assert fa.read() == fb.read()
    sa, sb = (json.load(open(os.path.join(d, "summary.json"))) for d in (py_dir, cli_dir))
    for key in WALL_CLOCK:
        sa.pop(key), sb.pop(key)
    assert sa == sb
    # another seed is another run
    other = grains.run(dict(PARAMS, seed=22), str(tmp_path / "other"))
    assert not np.array_equal(other.final.x, run.final.x)


def test_parameters_round_trip_exactly(library, tmp_path):
    eta = 0.30000000000000004
    run = grains.run({"n": 40, "measure": 5, "eta": eta, "seed": 9007199254740993}, str(tmp_path / "r"))
    assert run.parameters["eta"] == eta and run.seed == 9007199254740993
    # the string form of grains/api.h gives the same run
    same = grains.run("n = 40; measure = 5; eta = 0.30000000000000004; seed = 9007199254740993", str(tmp_path / "s"))
    np.testing.assert_array_equal(same.velocity.counts, run.velocity.counts)
    assert grains.params_text({"eta": np.float64(0.5), "n": np.int64(40)}) == "eta = 0.5\nn = 40\n"


def test_bad_parameters_raise_with_grains_message(library, cli, tmp_path):
    d = str(tmp_path / "out")
    with pytest.raises(grains.BadInputError) as e:
        grains.run({"n": 50, "eta": 2}, d)
    assert str(e.value) == "params:2: parameter 'eta': 2 is out of range [0, 1]"
    assert e.value.status == 2 and isinstance(e.value, ValueError)
    cli_msg = run_cli(cli, "run", "--set", "eta=2", "--out", d, check=False)
    assert cli_msg.returncode == 2 and "parameter 'eta': 2 is out of range [0, 1]" in cli_msg.stderr
    with pytest.raises(grains.BadInputError, match=r"^params:1: unknown parameter 'bogus'$"):
        grains.run({"bogus": 1}, d)
    with pytest.raises(grains.BadInputError, match="'wall' heats at the circular wall and needs box = circle"):
        grains.run({"drive": "wall"}, d)
    with pytest.raises(grains.BadInputError, match="parameter 'box': 'square' is not one of periodic circle"):
        grains.run({"box": "square"}, d)
    with pytest.raises(grains.BadInputError, match="holds a line break"):
        grains.run({"eta": "0.5\nn = 3"}, d)
    with pytest.raises(grains.BadInputError, match="no booleans"):
        grains.run({"n": True}, d)
    assert not os.path.exists(d)  # nothing written


def test_a_run_directory_is_not_overwritten_without_force(library, tmp_path):
    d = str(tmp_path / "r")
    first = grains.run({"n": 40, "measure": 5, "seed": 1}, d)
    with pytest.raises(grains.BadInputError, match="--force"):
        grains.run({"n": 40, "measure": 5, "seed": 2}, d)
    assert grains.load(d).seed == 1
    second = grains.run({"n": 40, "measure": 5, "seed": 2}, d, force=True)
    assert second.seed == 2 and not np.array_equal(second.final.x, first.final.x)
    with pytest.raises(grains.BadInputError):
        grains.resume(d)  # a finished run has no checkpoint


def test_a_failure_while_running_is_run_failed(library, tmp_path, monkeypatch):
    # README: GRAINS_TEST_FAIL_WRITE makes the write of the matching files fail (ENOSPC)
    monkeypatch.setenv("GRAINS_TEST_FAIL_WRITE", "data.h5")
    d = str(tmp_path / "r")
    with pytest.raises(grains.RunFailedError, match=r"cannot write '.*data.h5': No space left on device") as e:
        grains.run({"n": 40, "measure": 5}, d)
    assert e.value.status == 1
    assert not os.path.exists(os.path.join(d, "summary.json"))


def test_ctrl_c_writes_a_checkpoint(library, tmp_path):
    """SIGINT during a run (Ctrl-C in a notebook): grains catches it, writes a checkpoint and
    returns 3; python's own handler is back afterwards."""
    d = str(tmp_path / "r")
    # a run of many seconds (10^4 disks, 2000 collisions per disk), interrupted after 1 s
    timer = threading.Timer(1.0, os.kill, (os.getpid(), signal.SIGINT))
    before = signal.getsignal(signal.SIGINT)
    timer.start()
    try:
        with pytest.raises(grains.RunInterruptedError, match="interrupted by signal 2.*grains resume") as e:
            grains.run({"n": 10000, "phi": 0.05, "measure": 2000, "equilibrate": 1}, d)
    finally:
        timer.cancel()
    assert e.value.status == 3
    assert any(os.path.exists(os.path.join(d, "checkpoint-%d.h5" % k)) for k in (0, 1))
    with pytest.raises(grains.RunDirError, match="interrupted run"):
        grains.load(d)
    assert signal.getsignal(signal.SIGINT) is before
    with pytest.raises(KeyboardInterrupt):  # python's handler again
        os.kill(os.getpid(), signal.SIGINT)
        time.sleep(2)


def test_library_not_found(tmp_path, monkeypatch):
    from grains import library
    monkeypatch.setattr(library, "_lib", None)
    monkeypatch.setenv("GRAINS_LIBRARY", str(tmp_path / "libnone.so"))
    with pytest.raises(grains.LibraryError, match="libgrains.so not found.*libnone.so"):
        grains.run({}, str(tmp_path / "r"))
    (tmp_path / "libbad.so").write_bytes(b"not a library")
    monkeypatch.setenv("GRAINS_LIBRARY", str(tmp_path / "libbad.so"))
    with pytest.raises(grains.LibraryError, match="cannot load"):
        grains.api_version()
