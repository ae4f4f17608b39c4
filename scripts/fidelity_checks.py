#!/usr/bin/python3
"""Calculations behind the causes of presets/paper_values.tsv (docs/reproduce.md, "Causes
of the remaining differences"), from the runs of a `grains reproduce --out DIR`:

  scripts/fidelity_checks.py density DIR     density variation within the rings at N = 350,
                                             phi = 0.02, eta = 0.9 with the wall's contact
                                             layer left out (0, 2, 4, 8 disk radii)
  scripts/fidelity_checks.py alpha1 DIR      the mean local exponent over u = 0.25-1 (the
                                             low-velocity slope) and 2-3, 3-5 (the tail) of
                                             ring 0.4-0.6 at the boundary2 points, beside the
                                             two-segment fit's alpha_1, alpha_2
  scripts/fidelity_checks.py qlaw DIR        the q-law exponent over the points with
                                             N phi <= 1, 2, 5, 10, 20, 40, all (eta = 0.8)

Reads DIR/workspace/*/statepoint.json, analysis.json, summary.json, data.h5 and
ring*_local_exponent.tsv; needs h5py and numpy (Debian's python3: /usr/bin/python3)."""
import glob, json, sys
import numpy as np


def runs(top, **sel):
    out = []
    for d in sorted(glob.glob(top + '/workspace/*/')):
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
    for d, sp, a, s in runs(top, drive='wall', n=350, phi=0.02, eta=0.9, box='circle'):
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
              ('phi=0.03', dict(phi=0.03, eta=0.7), 1.9), ('phi=0.05', dict(phi=0.05, eta=0.7), 1.7)]
    print('point (N=350, ring 0.4-0.6)\tpaper alpha_1\treplicas\tlocal 0.25-1\tfit alpha_1\tv_c\tlocal 2-3\tlocal 3-5\tfit alpha_2')
    for name, sel, paper in points:
        rs = [r for r in runs(top, drive='wall', n=350, box='circle', **sel)]
        if not rs:
            continue
        v = np.array([(local_mean(d + 'ring2_local_exponent.tsv', 0.25, 1.0), a['rings'][2]['alpha_1'], a['rings'][2]['v_c'],
                       local_mean(d + 'ring2_local_exponent.tsv', 2, 3), local_mean(d + 'ring2_local_exponent.tsv', 3, 5),
                       a['rings'][2]['alpha_2']) for d, sp, a, s in rs], dtype=float)
        print('%s\t%.1f\t%d\t%s' % (name, paper, len(v), '\t'.join('%.2f' % x for x in v.mean(0))))


def qlaw(top):
    pts = {}
    for d, sp, a, s in runs(top, drive='wall', eta=0.8, box='circle'):
        pts.setdefault((sp['n'], sp['phi']), []).append(s['q'])
    rows = sorted((n * p, np.mean(q)) for (n, p), q in pts.items())
    x, y = np.log([r[0] for r in rows]), np.log([r[1] for r in rows])
    print('N phi <=\tpoints\texponent')
    for cut in (1, 2, 5, 10, 20, 40, float('inf')):
        m = np.array([r[0] <= cut * (1 + 1e-12) for r in rows])
        if m.sum() >= 3:
            print('%g\t%d\t%.3f' % (cut, m.sum(), np.polyfit(x[m], y[m], 1)[0]))


if __name__ == '__main__':
    if len(sys.argv) != 3 or sys.argv[1] not in ('density', 'alpha1', 'qlaw'):
        sys.exit(__doc__)
    {'density': density, 'alpha1': alpha1, 'qlaw': qlaw}[sys.argv[1]](sys.argv[2])
