"""grains.load_sweep reads the tables of a tiny sweep: one row per run whose numbers are
the runs' own summary.json numbers, and the summary table's means and standard errors."""

import math
import os

import numpy as np
import pytest

import grains
from conftest import run_cli

SPEC = """\
replicas = 2
seed = 4
analyze = no
n = 40
measure = 10
eta = 0.5, 0.9
"""


@pytest.fixture(scope="module")
def sweep_dir(cli, tmp_path_factory):
    base = tmp_path_factory.mktemp("sweep")
    spec = base / "spec"
    spec.write_text(SPEC)
    d = str(base / "out")
    run_cli(cli, "sweep", str(spec), "--out", d, "--quiet", "--jobs", "2")
    return d


def test_results_table(sweep_dir):
    t = grains.load_sweep(sweep_dir, as_frame=False)
    assert isinstance(t, dict)
    assert list(t)[:3] == ["id", "point", "replica"]
    assert t["id"].dtype.kind == "U" and t["point"].dtype == np.int64
    np.testing.assert_array_equal(t["point"], [0, 0, 1, 1])
    np.testing.assert_array_equal(t["replica"], [0, 1, 0, 1])
    np.testing.assert_array_equal(t["eta"], [0.5, 0.5, 0.9, 0.9])
    assert list(t["box"]) == ["periodic"] * 4 and t["n"].dtype == np.int64
    assert len(set(t["seed"])) == 4
    for k, run_id in enumerate(t["id"]):
        run = grains.load(os.path.join(sweep_dir, "workspace", run_id))
        # the table prints the shortest text that reads back as the same double
        assert t["temperature"][k] == run.summary["temperature"]
        assert t["collisions"][k] == run.summary["collisions"]
        assert t["seed"][k] == run.seed
        assert run.parameters["eta"] == t["eta"][k]


def test_summary_table(sweep_dir):
    r = grains.load_sweep(sweep_dir, as_frame=False)
    s = grains.load_sweep(sweep_dir, table="summary", as_frame=False)
    np.testing.assert_array_equal(s["point"], [0, 1])
    np.testing.assert_array_equal(s["replicas"], [2, 2])
    for p in (0, 1):
        x = r["temperature"][r["point"] == p]
        assert s["temperature.mean"][p] == pytest.approx(x.mean(), rel=1e-15)
        # standard error of the mean: sample standard deviation (m - 1) over sqrt(m)
        assert s["temperature.sem"][p] == pytest.approx(x.std(ddof=1) / math.sqrt(x.size), rel=1e-12)
    assert math.isnan(s["wall_seconds.sem"][0]) is False


def test_pandas_or_a_dict(sweep_dir):
    try:
        import pandas  # noqa: F401
    except ImportError:
        assert isinstance(grains.load_sweep(sweep_dir), dict)
        with pytest.raises(ImportError, match="pandas"):
            grains.load_sweep(sweep_dir, as_frame=True)
        return
    frame = grains.load_sweep(sweep_dir)
    assert list(frame["eta"]) == [0.5, 0.5, 0.9, 0.9]


def test_not_a_sweep(tmp_path, wall_run):
    with pytest.raises(grains.RunDirError, match="no such directory"):
        grains.load_sweep(tmp_path / "nonesuch")
    with pytest.raises(grains.RunDirError, match="no results.tsv .not a sweep directory"):
        grains.load_sweep(wall_run)
    with pytest.raises(ValueError, match="table must be one of"):
        grains.load_sweep(tmp_path, table="other")
    (tmp_path / "results.tsv").write_text("id\tpoint\nabc\t0\t7\n")
    with pytest.raises(grains.RunDirError, match="line 2 has 3 columns, the header 2"):
        grains.load_sweep(tmp_path)
