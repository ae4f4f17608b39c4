"""grains.distribution and grains.transform give the numbers of grains analyze's tables
(pdf.tsv, transform_folded.tsv, transform_positive.tsv; printed with 10 digits), and the
transform of an exact Gaussian is the straight line of slope -2."""

import math

import numpy as np
import pytest

import grains

RTOL = 2e-9  # the tables print 10 significant digits


def test_distribution_is_pdf_tsv(wall_run):
    run = grains.load(wall_run)
    d = grains.distribution(run.velocity)
    pdf = run.table("pdf")
    np.testing.assert_array_equal(d["count"], pdf["count"])
    np.testing.assert_allclose(d["u"], pdf["u"], rtol=RTOL)
    np.testing.assert_allclose(d["P"], pdf["P"], rtol=RTOL, atol=0)
    np.testing.assert_allclose(d["density"], pdf["density"], rtol=RTOL, atol=0)
    assert d["sigma_x"] == run.analysis["sigma_x"]
    # the normalisation is a fitted peak, not the fullest bin
    assert d["peak"] != float(run.velocity.counts.max())


@pytest.mark.parametrize("folded", [True, False])
def test_transform_is_the_analysis_table(wall_run, folded):
    run = grains.load(wall_run)
    for prefix, hist in [("", run.velocity)] + [("ring%d_" % r.index, r.histogram) for r in run.rings]:
        t = grains.transform(hist, folded=folded)
        table = run.table(prefix + ("transform_folded" if folded else "transform_positive"))
        v = t["valid"]
        assert int(v.sum()) == len(table)
        assert len(table) > (5 if prefix == "" else -1)
        np.testing.assert_array_equal(t["count"][v], table["count"])
        np.testing.assert_allclose(t["u"][v], table["u"], rtol=RTOL)
        np.testing.assert_allclose(t["P"][v], table["P"], rtol=RTOL)
        np.testing.assert_allclose(t["y"][v], table["y"], rtol=RTOL, atol=1e-12)
        np.testing.assert_allclose(t["y_err"][v], table["y_err"], rtol=1e-5)
    if folded:
        assert t["norm_rel_err"] == pytest.approx(run.analysis["rings"][-1]["norm_rel_err"], rel=1e-9)


def gaussian_histogram(sigma=1.3, nbins=800, per_bin=1e7):
    """Counts proportional to an exact Gaussian (rounded), symmetric about 0."""
    lo, hi = -8 * sigma, 8 * sigma
    w = (hi - lo) / nbins
    centres = lo + (np.arange(nbins) + 0.5) * w
    counts = np.rint(per_bin * np.exp(-centres ** 2 / (2 * sigma ** 2))).astype(np.uint64)
    n = int(counts.sum())
    c = counts.astype(float)
    return grains.Histogram(counts, lo, hi, 0, 0, n, float((c * centres).sum()), float((c * centres ** 2).sum()),
                            float((c * centres ** 4).sum()))


def test_a_gaussian_is_a_line_of_slope_minus_two():
    h = gaussian_histogram()
    t = grains.transform(h)
    v = t["valid"] & (t["u"] > 0.3) & (t["u"] < 3.0)
    # P = exp(-u^2/2) exactly: y = -ln(u^2/2) = ln 2 - 2 ln u (bin-width effects ~1e-4)
    np.testing.assert_allclose(t["y"][v], math.log(2) - 2 * t["x"][v], atol=2e-3)
    slope = np.polyfit(t["x"][v], t["y"][v], 1)[0]
    assert slope == pytest.approx(-2.0, abs=2e-3)
    assert grains.distribution(h)["peak"] == pytest.approx(1e7, rel=1e-4)
