#!/usr/bin/python3
"""Calculations behind the causes of presets/paper_values.tsv (docs/reproduce.md, "Causes
of the remaining differences"), from the runs of a `grains reproduce --out DIR`:

  scripts/fidelity_checks.py density DIR     density variation within the rings at N = 350,
                                             phi = 0.02, eta = 0.9 with the wall's contact
                                             layer left out (0, 2, 4, 8 disk radii)
  scripts/fidelity_checks.py alpha1 DIR      the mean local exponent over u = 0.25-1 (the
                                             low-velocity slope; replica mean +- s.e., and
                                             whether it is within the paper's reading, the
                                             report's check local_exponent:0.25-1) and 2-3,
                                             3-5 (the tail) of ring 0.4-0.6 at the boundary2
                                             points and of rings 0-2 of boundaryexample,
                                             beside the two-segment fit's alpha_1, alpha_2
  scripts/fidelity_checks.py qlaw DIR        the q-law exponent over the points with
                                             N phi <= 1, 2, 5, 10, 20, 40, all (eta = 0.8)
  scripts/fidelity_checks.py tail DIR        straight-line slopes of -ln(-ln P) of rings
                                             0.4-0.6, 0.6-0.8, 0.8-1 at N = 350, phi = 0.05,
                                             eta = 0.8 (boundaryexample) over windows of u,
                                             with the sparse tail bins merged to 30 counts
                                             as the fits do (GRAINS_FIT_MIN_POINT_COUNT)
  scripts/fidelity_checks.py tail DIR N PHI ETA RING
                                             the same at another wall point and ring
  scripts/fidelity_checks.py local DIR N PHI ETA
                                             the whole box's mean local exponent over windows
                                             of u, beside the fits' alpha, alpha_1, alpha_2
  scripts/fidelity_checks.py cluster DIR N PHI ETA
                                             our clustering classifier (analysis.json
                                             cluster.class, clustered, largest_fraction) and
                                             q of every replica at a wall point
  scripts/fidelity_checks.py paperq          the exponents implied by the paper's own q
                                             (1.3, 0.13, 0.013 at N phi = 0.1, 8, 40)
  scripts/fidelity_checks.py nearcluster DIR ring 0.4-0.6 at N = 350 on the way to the
                                             cluster: q, the q-law exponent between
                                             neighbouring points, cluster.class, alpha_1,
                                             kurtosis, and the kurtosis that the ring's own
                                             temperature profile would give a mixture of
                                             Gaussians (3 <T^2>/<T>^2), at eta = 0.7 against
                                             phi (boundary2) and at phi = 0.05 against eta
                                             (every figure's runs there, by measure)

Each check reads only the runs of the figure its cause is about (density: profile_phi,
alpha1 and the point form of tail: boundary2, tail: boundaryexample, local: diffN,
cluster and qlaw: collapse) when DIR/figures/<figure>/runs/*.results.tsv lists them, so a
workspace shared by every figure (a whole `grains reproduce`, whose figures share points
at other measures) gives the same numbers as one made by `--figure <figure>` alone.

Reads DIR/workspace/*/statepoint.json, analysis.json, summary.json, data.h5,
ring*_local_exponent.tsv, ring*_pdf.tsv and ring*_transform_folded.tsv; needs h5py and numpy (Debian's python3: /usr/bin/python3)."""
import glob, json, sys
import numpy as np


def figure_ids(top, figure):
    """The run ids of FIGURE's groups (DIR/figures/FIGURE/runs/*.results.tsv), or None when
    DIR has no such tables: a workspace shared by several figures holds runs of the same
    point with other measures (profile_phi's eta = 0.9 at 500, boundary2's at 2000), and a
    cause quotes the runs of its own figure."""
    tables = glob.glob('%s/figures/%s/runs/*.results.tsv' % (top, figure))
    if not tables:
        return None
    ids = set()
    for t in tables:
        for l in open(t):
            if not l.startswith('id\t'):
                ids.add(l.split('\t', 1)[0])
    return ids


def runs(top, figure=None, **sel):
    out = []
    ids = figure_ids(top, figure) if figure else None
    for d in sorted(glob.glob(top + '/workspace/*/')):
        if ids is not None and d.rstrip('/').split('/')[-1] not in ids:
            continue
        try:
            sp = json.load(open(d + 'statepoint.json'))
            a = json.load(open(d + 'analysis.json'))
            s = json.load(open(d + 'summary.json'))
        except (OSError, ValueError):
            continue
        if all(str(sp.get(k)) == str(v) for k, v in sel.items()):
            out.append((d, sp, a, s))
    return out


def ring_variation(edges, obs, reach, ring, cut):
    """(max - min)/mean of 4 equal sub-rings of ring (0..4, width 0.2 R = 0.2), over the
    area centres reach, up to radius cut; an annulus's count is shared by area."""
    sub = np.linspace(0.2 * ring, min(0.2 * (ring + 1), cut), 5)
    rho = []
    for j in range(4):
        o = area = 0.0
        for b in range(len(obs)):
            top = min(edges[b + 1], reach)
            lo, hi = max(edges[b], sub[j]), min(top, sub[j + 1])
            if hi <= lo or top <= edges[b]:
                continue
            o += obs[b] * (hi * hi - lo * lo) / (top * top - edges[b] ** 2)
            area += np.pi * (hi * hi - lo * lo)
        rho.append(o / area)
    rho = np.array(rho)
    return (rho.max() - rho.min()) / rho.mean()


def density(top):
    import h5py
    print('run\tmeasure\tanalysis.json ring_density_variation_max\twithout 0/2/4/8 disk radii at the wall (largest over rings)')
    for d, sp, a, s in runs(top, 'profile_phi', drive='wall', n=350, phi=0.02, eta=0.9, box='circle'):
        f = h5py.File(d + 'data.h5', 'r')
        edges, obs = f['profiles/r_edges'][:], f['profiles/observations'][:]
        r_disk = (sp['phi'] / sp['n']) ** 0.5 * sp['size']
        reach = sp['size'] - r_disk
        v = [max(ring_variation(edges, obs, reach, k, reach - m * r_disk) for k in range(5)) for m in (0, 2, 4, 8)]
        print('%s\t%g\t%.3f\t%s' % (d.split('/')[-2][:8], sp['measure'], a['ring_density_variation_max'],
                                    ' / '.join('%.3f' % x for x in v)))


def local_mean(path, lo, hi):
    rows = [l.split('\t') for l in open(path) if not l.startswith('#')]
    u = np.array([float(r[0]) for r in rows])
    al = np.array([float(r[6]) for r in rows])
    m = (u >= lo) & (u <= hi) & np.isfinite(al)
    return al[m].mean() if m.any() else float('nan')


def alpha1(top):
    points = [('eta=0.8', dict(phi=0.02, eta=0.8), 1.8), ('eta=0.7', dict(phi=0.02, eta=0.7), 1.8),
              ('eta=0.6', dict(phi=0.02, eta=0.6), 1.8), ('eta=0.5', dict(phi=0.02, eta=0.5), 1.8),
              ('eta=0.4', dict(phi=0.02, eta=0.4), 1.6), ('phi=0.01', dict(phi=0.01, eta=0.7), 1.8),
              ('phi=0.02', dict(phi=0.02, eta=0.7), 1.8),
              ('phi=0.03', dict(phi=0.03, eta=0.7), 1.9), ('phi=0.05', dict(phi=0.05, eta=0.7), 1.7)]
    print('point (N=350; the report\'s check: local 0.25-1 within 2 sqrt(se^2 + 0.1^2) of the paper)\tpaper alpha_1\t'
          'replicas\tlocal 0.25-1 +- se\twithin the reading\tfit alpha_1\tv_c\tlocal 2-3\tlocal 3-5\tfit alpha_2')
    todo = [('boundary2 ' + name, 'boundary2', 2, sel, paper) for name, sel, paper in points]
    todo += [('boundaryexample ring %d' % k, 'boundaryexample', k, dict(phi=0.05, eta=0.8), paper)
             for k, paper in ((0, 1.7), (1, 1.7), (2, 1.8))]
    for name, figure, k, sel, paper in todo:
        rs = [r for r in runs(top, figure, drive='wall', n=350, box='circle', **sel)]
        if not rs:
            continue
        f = 'ring%d_local_exponent.tsv' % k
        v = np.array([(local_mean(d + f, 0.25, 1.0), a['rings'][k]['alpha_1'], a['rings'][k]['v_c'],
                       local_mean(d + f, 2, 3), local_mean(d + f, 3, 5), a['rings'][k]['alpha_2'])
                      for d, sp, a, s in rs], dtype=float)
        m = v.mean(0)
        se = v[:, 0].std(ddof=1) / np.sqrt(len(v)) if len(v) > 1 else 0.0
        tol = 2 * np.hypot(se, 0.1)
        print('%s\t%.1f\t%d\t%.3f +- %.3f\t%s (%+.2f, 2 sigma = %.2f)\t%s' % (
            name, paper, len(v), m[0], se, 'yes' if abs(m[0] - paper) <= tol else 'no', m[0] - paper, tol,
            '\t'.join('%.2f' % x for x in m[1:])))


def qlaw(top):
    pts = {}
    for d, sp, a, s in runs(top, 'collapse', drive='wall', eta=0.8, box='circle'):
        pts.setdefault((sp['n'], sp['phi']), []).append(s['q'])
    rows = sorted((n * p, np.mean(q)) for (n, p), q in pts.items())
    x, y = np.log([r[0] for r in rows]), np.log([r[1] for r in rows])
    print('N phi <=\tpoints\texponent')
    for cut in (1, 2, 5, 10, 20, 40, float('inf')):
        m = np.array([r[0] <= cut * (1 + 1e-12) for r in rows])
        if m.sum() >= 3:
            print('%g\t%d\t%.3f' % (cut, m.sum(), np.polyfit(x[m], y[m], 1)[0]))


def merged_transform(d, ring, need=30):
    """The folded transform of a ring with the fits' merging (docs/analysis.md): from the
    first bin the analysis kept, a bin with >= need counts is a point, sparser ones are
    merged with the next until the group holds need counts (the last unfinished group
    dropped); P = the group's mean count per bin / the transform's normalisation, placed
    at the bin centres' count-weighted mean of ln u (close to grains' exponential
    placement). Returns u, y, y_err."""
    pdf = np.array([[float(v) for v in l.split('\t')] for l in open(d + 'ring%d_pdf.tsv' % ring)
                    if not l.startswith('#')])
    tr = np.array([[float(v) for v in l.split('\t')] for l in open(d + 'ring%d_transform_folded.tsv' % ring)
                   if not l.startswith('#')])
    u_all, c_all = pdf[:, 1], pdf[:, 2]
    pos = u_all > 0
    up, cp = u_all[pos], c_all[pos]
    cn = c_all[~pos][::-1][:len(up)] if (~pos).sum() >= len(up) else np.zeros(len(up))
    folded = cp + cn
    norm = (tr[0, 2] / 2) / tr[0, 3]  # count / (nsides P) of a kept bin
    start = np.searchsorted(up, tr[0, 0] - 1e-12)
    us, ys, es = [], [], []
    i = start
    while i < len(up):
        j, c = i, 0.0
        while j < len(up) and c < need:
            c += folded[j]
            j += 1
        if c < need:
            break
        P = c / (j - i) / 2 / norm
        if 0 < P < 1:
            w = folded[i:j]
            us.append(np.exp((w * np.log(up[i:j])).sum() / w.sum()))
            ys.append(-np.log(-np.log(P)))
            es.append(1 / (np.sqrt(c) * -np.log(P)))
        i = j
    return np.array(us), np.array(ys), np.array(es)


def slope(u, y, e, lo, hi):
    m = (u >= lo) & (u < hi)
    if m.sum() < 3:
        return float('nan'), float('nan')
    x, w = np.log(u[m]), 1 / e[m] ** 2
    A = np.vstack([np.ones(m.sum()), x]).T
    cov = np.linalg.inv(A.T @ (A * w[:, None]))
    p = cov @ (A.T @ (w * y[m]))
    chi = (w * (y[m] - A @ p) ** 2).sum() / max(1, m.sum() - 2)
    return -p[1], np.sqrt(cov[1, 1] * max(1.0, chi))


def tail(top, n=350, phi=0.05, eta=0.8, rings=(2, 3, 4), figure='boundaryexample'):
    windows = [(0.5, 1.2), (1.2, 2), (2, 3), (3, 4.5), (4.5, 99)]
    print('run\tring\t' + '\t'.join('slope u=%g-%g' % w for w in windows) + '\tu_max\tanalysis alpha_3, second_crossover')
    for d, sp, a, s in runs(top, figure, drive='wall', n=n, phi=phi, eta=eta, box='circle'):
        for k in rings:
            u, y, e = merged_transform(d, k)
            cells = ['%.2f +- %.2f' % slope(u, y, e, lo, hi) for lo, hi in windows]
            r = a['rings'][k]
            print('%s\t%d\t%s\t%.1f\t%.2f, %s' % (d.split('/')[-2][:8], k, '\t'.join(cells), u.max(),
                                                   r.get('alpha_3', float('nan')), r.get('second_crossover')))

def local(top, n, phi, eta, figure='diffN'):
    windows = [(0.25, 1), (1, 2), (2, 3), (3, 4), (4, 99)]
    print('run\t' + '\t'.join('local u=%g-%g' % w for w in windows) + '\tu_max\talpha\talpha_1\talpha_2\tv_c\tq')
    for d, sp, a, s in runs(top, figure, drive='wall', n=n, phi=phi, eta=eta, box='circle'):
        u = np.array([float(l.split('\t')[0]) for l in open(d + 'local_exponent.tsv') if not l.startswith('#')])
        print('%s\t%s\t%.1f\t%.2f\t%.2f\t%.2f\t%.2f\t%.4g' % (
            d.split('/')[-2][:8], '\t'.join('%.2f' % local_mean(d + 'local_exponent.tsv', lo, hi) for lo, hi in windows),
            u.max(), a['alpha'], a['alpha_1'], a['alpha_2'], a['v_c'], s['q']))


def cluster(top, n, phi, eta, figure='collapse'):
    print('run\tclass\tclustered\tlargest_fraction\tq')
    for d, sp, a, s in runs(top, figure, drive='wall', n=n, phi=phi, eta=eta, box='circle'):
        c = a.get('cluster', {})
        print('%s\t%s\t%s\t%.3f\t%.4g' % (d.split('/')[-2][:8], c.get('class'), c.get('clustered'),
                                           c.get('largest_fraction', float('nan')), s['q']))


def ring_mixing(d, ring=2):
    """<T^2>/<T>^2 over ring (0.2 R wide) from profiles.tsv, weights density x annulus area:
    a mixture of Gaussians of the ring's local temperatures has kurtosis 3 times this."""
    p = np.array([[float(x) for x in l.split('\t')] for l in open(d + 'profiles.tsv') if not l.startswith('#')])
    m = (p[:, 2] > 0.2 * ring) & (p[:, 2] <= 0.2 * (ring + 1))
    w, T = p[m, 3] * (p[m, 1] ** 2 - p[m, 0] ** 2), p[m, 5]
    return (w * T * T).sum() * w.sum() / (w * T).sum() ** 2


def nearcluster(top):
    def cells(rs):
        r2 = [a['rings'][2] for d, sp, a, s in rs]
        return '%d\t%.4f\t%s\t%.2f\t%.2f\t%.2f\t%.3f' % (
            len(rs), np.mean([s['q'] for d, sp, a, s in rs]),
            '/'.join(sorted(set(a['cluster']['class'] for d, sp, a, s in rs))),
            np.mean([r['alpha_1'] for r in r2]),
            np.mean([local_mean(d + 'ring2_local_exponent.tsv', 0.25, 1.0) for d, sp, a, s in rs]),
            np.mean([r['kurtosis_x'] for r in r2]), 3 * np.mean([ring_mixing(d) for d, sp, a, s in rs]))
    head = 'replicas\tq\tcluster.class\tfit alpha_1\tlocal 0.25-1\tkurtosis_x\tmixture kurtosis'
    print('boundary2, eta = 0.7 (paper alpha_1: 1.8, 1.8, 1.9, 1.7)\nphi\t' + head + '\tq-law exponent from the point before')
    prev = None
    for phi in (0.01, 0.02, 0.03, 0.05):
        rs = runs(top, 'boundary2', drive='wall', n=350, box='circle', eta=0.7, phi=phi)
        if not rs:
            continue
        q = np.mean([s['q'] for d, sp, a, s in rs])
        b = '%.2f' % (np.log(q / prev[1]) / np.log(phi / prev[0])) if prev else ''
        print('%g\t%s\t%s' % (phi, cells(rs), b))
        prev = (phi, q)
    print('phi = 0.05, the runs of every figure there\neta, measure\t' + head)
    pts = {}
    for r in runs(top, drive='wall', n=350, box='circle', phi=0.05):
        pts.setdefault((r[1]['eta'], r[1]['measure']), []).append(r)
    for key in sorted(pts, reverse=True):
        print('%g, %g\t%s' % (key[0], key[1], cells(pts[key])))


def paperq():
    pts = [(0.1, 1.3), (8.0, 0.13), (40.0, 0.013)]  # N phi, q of the collapse figure's panels (a), (b), (c)
    x, y = np.log([p[0] for p in pts]), np.log([p[1] for p in pts])
    print('panels (a)-(b): exponent ln(0.13/1.3)/ln(8/0.1) = %.3f' % ((y[1] - y[0]) / (x[1] - x[0])))
    print('panels (b)-(c): exponent ln(0.013/0.13)/ln(40/8) = %.3f' % ((y[2] - y[1]) / (x[2] - x[1])))
    print('least squares over the three: %.3f (the paper: -1/2)' % np.polyfit(x, y, 1)[0])
    print('q at N phi = 40 from (b) with exponent -1/2: 0.13 (8/40)^(1/2) = %.4f (the paper: 0.013)' % (0.13 * (8 / 40) ** 0.5))


if __name__ == '__main__':
    if sys.argv[1:2] in (['local'], ['cluster']) and len(sys.argv) == 6:
        {'local': local, 'cluster': cluster}[sys.argv[1]](sys.argv[2], int(sys.argv[3]), float(sys.argv[4]),
                                                          float(sys.argv[5]))
        sys.exit(0)
    if sys.argv[1:2] == ['nearcluster'] and len(sys.argv) == 3:
        nearcluster(sys.argv[2])
        sys.exit(0)
    if sys.argv[1:] == ['paperq']:
        paperq()
        sys.exit(0)
    if sys.argv[1:2] == ['tail'] and len(sys.argv) == 7:
        tail(sys.argv[2], int(sys.argv[3]), float(sys.argv[4]), float(sys.argv[5]), (int(sys.argv[6]),), 'boundary2')
        sys.exit(0)
    if len(sys.argv) != 3 or sys.argv[1] not in ('density', 'alpha1', 'qlaw', 'tail'):
        sys.exit(__doc__)
    {'density': density, 'alpha1': alpha1, 'qlaw': qlaw, 'tail': tail}[sys.argv[1]](sys.argv[2])
