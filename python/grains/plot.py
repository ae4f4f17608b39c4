"""The paper's two panels of a velocity distribution, with matplotlib:
(a) P(v_x/sigma_x), maximum 1, on a log scale; (b) -ln(-ln P) against ln(v_x/sigma_x),
where a stretched exponential P = exp(-beta u^alpha) is a straight line of slope
-alpha (a Gaussian: slope -2, y = ln 2 - 2x; Rouyer & Menon's alpha = 1.5 dashed).
"""

import math

import numpy as np

from . import vdist


def _histogram_of(source):
    """A Histogram from a Run (its whole-gas velocity histogram), a Ring or a Histogram."""
    if hasattr(source, "velocity") and hasattr(source, "summary"):
        if source.velocity is None:
            raise ValueError("%r has no velocity histogram" % (source,))
        return source.velocity
    if hasattr(source, "histogram") and hasattr(source, "r_min"):
        return source.histogram
    if hasattr(source, "counts") and hasattr(source, "sum2"):
        return source
    raise TypeError("expected a grains Run, Ring or Histogram, not %r" % type(source).__name__)


def plot_velocity_distribution(sources, labels=None, folded=True, min_count=vdist.MIN_COUNT, axes=None,
                               references=True):
    """Draw P(v_x/sigma_x) and -ln(-ln P) against ln(v_x/sigma_x) for one or more runs,
    rings or histograms. Returns (figure, (ax_P, ax_transform)).

    labels: one per source (default: the seed of a run, the ring's range, or a number);
    folded: the transform of P(|v_x|) (twice the statistics; as the fits of grains analyze)
    or of the v_x > 0 side; min_count: least count of a bin in the transform; axes: two
    matplotlib axes to draw into (default: a new figure); references: the slope -2 and
    -1.5 lines in panel (b).
    """
    import matplotlib.pyplot as plt

    if not isinstance(sources, (list, tuple)):
        sources = [sources]
    if labels is None:
        labels = []
        for k, s in enumerate(sources):
            if hasattr(s, "r_min") and s.r_min is not None:
                labels.append("%.1f < r <= %.1f" % (s.r_min, s.r_max))
            elif hasattr(s, "seed") and hasattr(s, "parameters"):
                labels.append("seed %s" % s.seed)
            else:
                labels.append(str(k))
    if len(labels) != len(sources):
        raise ValueError("%d labels for %d sources" % (len(labels), len(sources)))
    if axes is None:
        fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    else:
        fig = axes[0].figure
    ax_p, ax_t = axes
    markers = "osD^<v>"
    xs = []
    for k, (source, label) in enumerate(zip(sources, labels)):
        h = _histogram_of(source)
        d = vdist.distribution(h)
        t = vdist.transform(h, folded=folded, min_count=min_count)
        m = markers[k % len(markers)]
        filled = d["count"] > 0
        ax_p.plot(d["u"][filled], d["P"][filled], m, ms=3, mfc="none", label=label)
        v = t["valid"]
        ax_t.errorbar(t["x"][v], t["y"][v], yerr=t["y_err"][v], fmt=m, ms=3, mfc="none", elinewidth=0.5,
                      label=label)
        xs.append(t["x"][v])
    ax_p.set_yscale("log")
    ax_p.set_xlabel(r"$v_x/\sigma_x$")
    ax_p.set_ylabel(r"$P(v_x/\sigma_x)$")
    ax_p.set_title("(a)")
    ax_t.set_xlabel(r"$\ln(v_x/\sigma_x)$")
    ax_t.set_ylabel(r"$-\ln\{-\ln[P(v_x/\sigma_x)]\}$")
    ax_t.set_title("(b)" + (" folded" if folded else ""))
    allx = np.concatenate(xs) if xs else np.array([])
    if references and allx.size:
        # over the data, from u = e^-2.5 on (the paper's plots start near u = 0.1)
        x = np.linspace(max(float(allx.min()), -2.5), float(allx.max()), 2)
        ax_t.plot(x, math.log(2.0) - 2.0 * x, "k-", lw=0.8, label="Gaussian (slope -2)")
        ax_t.plot(x, math.log(2.0) - 1.5 * x, "k--", lw=0.8, label="slope -1.5")
    ax_p.legend(fontsize="small")
    ax_t.legend(fontsize="small")
    fig.tight_layout()
    return fig, (ax_p, ax_t)
