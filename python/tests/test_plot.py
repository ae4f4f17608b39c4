"""The plotting helper draws the points of grains.transform and grains.distribution
(Agg backend: no display needed)."""

import math

import matplotlib

matplotlib.use("Agg")

import numpy as np  # noqa: E402
import pytest  # noqa: E402

import grains  # noqa: E402


def test_plot_draws_the_transform(wall_run, tmp_path):
    run = grains.load(wall_run)
    fig, (ax_p, ax_t) = grains.plot_velocity_distribution(run)
    t = grains.transform(run.velocity)
    v = t["valid"]
    points = ax_t.lines[0]  # the errorbar's data line
    np.testing.assert_array_equal(points.get_xdata(), t["x"][v])
    np.testing.assert_array_equal(points.get_ydata(), t["y"][v])
    # the Gaussian reference: y = ln 2 - 2x
    gauss = [line for line in ax_t.lines if line.get_label().startswith("Gaussian")][0]
    x, y = gauss.get_xdata(), gauss.get_ydata()
    np.testing.assert_allclose(y, math.log(2) - 2 * x)
    p = ax_p.lines[0].get_ydata()
    assert ax_p.get_yscale() == "log" and 0.8 < p.max() < 1.2  # maximum scaled to about 1
    out = tmp_path / "vdist.png"
    fig.savefig(out)
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_plot_rings_and_labels(wall_run):
    run = grains.load(wall_run)
    fig, (ax_p, ax_t) = grains.plot_velocity_distribution(run.rings[2:], folded=False)
    labels = [t.get_text() for t in ax_p.get_legend().get_texts()]
    assert labels == ["0.4 < r <= 0.6", "0.6 < r <= 0.8", "0.8 < r <= 1.0"]
    with pytest.raises(ValueError, match="2 labels for 1 sources"):
        grains.plot_velocity_distribution(run, labels=["a", "b"])
    with pytest.raises(TypeError, match="expected a grains Run"):
        grains.plot_velocity_distribution([42])
