"""Hostile input to the package (issue 28): a NUL byte in any string bound for the C
library is refused (ValueError, nothing written) instead of silently cutting the string;
a damaged run folder raises the package's own RunDirError, never a bare MemoryError,
RecursionError or UnicodeDecodeError, and never blocks on a FIFO."""

import os
import shutil

import h5py
import pytest

import grains

SMALL = {"n": 30, "measure": 5, "equilibrate": 1, "seed": 3}


@pytest.mark.parametrize("params", [
    {"n": 30, "measure": 5, "eta": "0.5\0garbage"},            # in a value
    {"n": 30, "measure": 5, "box\0x": "circle"},                # in a name
    "n = 30\nmeasure = 5\neta = 0.5\0\nphi = 0.2\n",            # in a parameter string
])
def test_nul_in_parameters_is_refused(library, tmp_path, params):
    out = tmp_path / "run"
    with pytest.raises(ValueError, match="NUL"):
        grains.run(params, str(out))
    assert not out.exists()


def test_nul_in_the_run_folder_is_refused(library, tmp_path):
    out = str(tmp_path / "run") + "\0elsewhere"
    with pytest.raises(ValueError, match="NUL"):
        grains.run(SMALL, out)
    assert os.listdir(str(tmp_path)) == []
    with pytest.raises(ValueError, match="NUL"):
        grains.resume(out)


def copy_run(src, tmp_path, name):
    dst = str(tmp_path / name)
    shutil.copytree(src, dst)
    return dst


def test_deeply_nested_json_is_a_run_dir_error(wall_run, tmp_path):
    d = copy_run(wall_run, tmp_path, "nested")
    with open(os.path.join(d, "analysis.json"), "w") as f:
        f.write("[" * 200000 + "]" * 200000)
    with pytest.raises(grains.RunDirError, match="analysis.json"):
        grains.load(d)


def test_a_table_that_is_not_utf8_is_a_run_dir_error(wall_run, tmp_path):
    d = copy_run(wall_run, tmp_path, "latin")
    name = next(n for n in os.listdir(d) if n.endswith(".tsv"))
    with open(os.path.join(d, name), "wb") as f:
        f.write(b"# u\xff\n1\n")
    with pytest.raises(grains.RunDirError, match="UTF-8"):
        grains.read_table(os.path.join(d, name))


def test_a_fifo_is_refused_not_read(wall_run, tmp_path):
    d = copy_run(wall_run, tmp_path, "fifo")
    os.unlink(os.path.join(d, "analysis.json"))
    os.mkfifo(os.path.join(d, "analysis.json"))
    with pytest.raises(grains.RunDirError, match="not a regular file"):
        grains.load(d)


def test_a_huge_declared_dataset_is_a_run_dir_error(wall_run, tmp_path):
    d = copy_run(wall_run, tmp_path, "huge")
    with h5py.File(os.path.join(d, "data.h5"), "r+") as f:
        del f["snapshots/state"]
        # 2^40 doubles declared, none stored (chunks never written)
        f.create_dataset("snapshots/state", shape=(1 << 20, 1 << 20), dtype="f8", chunks=(64, 64))
    with pytest.raises(grains.RunDirError):
        grains.load(d)


# ---- the second pass (issue 28): every entry point, not only grains.run ----

SWEEP = {"n": 20, "measure": 2, "equilibrate": 1, "eta": [0.5, 0.9]}


@pytest.mark.parametrize("spec", [
    "n = 20\nmeasure = 2\nequilibrate = 1\0eta = 0.5, 0.9\n",     # in SPEC text
    {"n": 20, "measure": 2, "eta": ["0.5\0", 0.9]},                # in a list value
])
def test_nul_in_a_sweep_spec_is_refused(library, tmp_path, spec):
    out = tmp_path / "sweep"
    with pytest.raises(grains.BadInputError, match="NUL"):
        grains.sweep(spec, str(out))
    assert not out.exists()


def test_nul_in_the_sweep_folder_is_refused(library, tmp_path):
    out = str(tmp_path / "sweep") + "\0elsewhere"
    with pytest.raises(grains.BadInputError, match="NUL"):
        grains.sweep(SWEEP, out)
    assert os.listdir(str(tmp_path)) == []


@pytest.mark.parametrize("kwargs", [{"jobs": -1}, {"jobs": 1 << 40}, {"jobs": "2"}, {"jobs": 1.5}, {"jobs": True},
                                    {"table": "bogus"}])
def test_bad_sweep_arguments_are_refused_before_anything_runs(library, tmp_path, kwargs):
    out = tmp_path / "sweep"
    with pytest.raises(grains.BadInputError):
        grains.sweep(SWEEP, str(out), **kwargs)
    assert not out.exists()


@pytest.mark.parametrize("call", [
    lambda out: grains.run([("n", 20)], out),
    lambda out: grains.sweep([("n", 20)], out),
    lambda out: grains.run({"drive": "uni\udcffform"}, out),        # a lone surrogate
    lambda out: grains.sweep({"drive": ["\udcff"]}, out),
    lambda out: grains.run(SMALL, None),
    lambda out: grains.resume(3),
])
def test_misused_arguments_raise_the_packages_error(library, tmp_path, call):
    out = str(tmp_path / "out")
    with pytest.raises(grains.BadInputError):
        call(out)
    assert not os.path.exists(out)


def test_a_bytes_path_runs_and_loads(library, tmp_path):
    out = os.fsencode(str(tmp_path / "run"))
    run = grains.run(SMALL, out)                      # the run made, then loaded from the same path
    assert run.n == SMALL["n"]
    assert grains.load(out).seed == run.seed
