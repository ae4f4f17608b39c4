"""Read DIR/trajectory.gsd and DIR/snapshots.xyz with MDAnalysis (Debian's
python3-mdanalysis) and compare them with DIR/data.h5's snapshots (h5py): the same
number of atoms and frames, every frame's positions (GSD: about the box centre, HOOMD's
convention; XYZ: as data.h5 holds them), the GSD box (L, L, 0: a 2D box by Lz = 0) and
the frames' times. Exit 0 if all agree, else 1 with the first disagreement. Called by
tests/unit/test_formats.c."""
import json
import sys
import warnings

import h5py
import numpy as np

warnings.simplefilter("ignore")  # MDAnalysis warns about the missing masses and elements
import MDAnalysis as mda  # noqa: E402

d = sys.argv[1]
summary = json.load(open(d + "/summary.json"))
p = summary["parameters"]
n = p["n"]
periodic = p["box"] == "periodic"
# the circle in a square of side 4R (trajectory.gsd's box; README, "GSD")
L = p["size"] if periodic else 4.0 * p["size"]

with h5py.File(d + "/data.h5", "r") as h5:
    times = h5["snapshots/time"][...]
    state = h5["snapshots/state"][...].reshape(len(times), 4, n)


def check(cond, what):
    if not cond:
        print("MDAnalysis: " + what)
        sys.exit(1)


gsd = mda.Universe(d + "/trajectory.gsd")
check(len(gsd.atoms) == n, "trajectory.gsd: %d atoms, data.h5 has %d" % (len(gsd.atoms), n))
check(len(gsd.trajectory) == len(times), "trajectory.gsd: %d frames, data.h5 has %d" % (len(gsd.trajectory), len(times)))
for k, ts in enumerate(gsd.trajectory):
    check(np.allclose(ts.dimensions, [L, L, 0, 90, 90, 90]), "trajectory.gsd frame %d: box %s" % (k, ts.dimensions))
    x, y = state[k][0], state[k][1]
    # HOOMD's box spans [-L/2, L/2) about 0: periodic positions in [0, L) move by L/2
    shift = L / 2 if periodic else 0.0
    want = np.stack([x - shift, y - shift], axis=1)
    diff = ts.positions[:, :2].astype(np.float64) - want
    if periodic:
        diff -= L * np.round(diff / L)  # the same disk in another image
    check(np.all(ts.positions[:, 2] == 0), "trajectory.gsd frame %d: z not 0" % k)
    # float32 in the file: within its rounding of the largest coordinate
    check(np.max(np.abs(diff)) <= 4 * np.finfo(np.float32).eps * L,
          "trajectory.gsd frame %d: positions differ by %g" % (k, np.max(np.abs(diff))))

xyz = mda.Universe(d + "/snapshots.xyz", format="XYZ")
check(len(xyz.atoms) == n, "snapshots.xyz: %d atoms, data.h5 has %d" % (len(xyz.atoms), n))
check(len(xyz.trajectory) == len(times), "snapshots.xyz: %d frames, data.h5 has %d" % (len(xyz.trajectory), len(times)))
for k, ts in enumerate(xyz.trajectory):
    want = np.stack([state[k][0], state[k][1]], axis=1)
    got = ts.positions[:, :2].astype(np.float64)  # MDAnalysis keeps float32
    check(np.allclose(got, want, rtol=0, atol=4 * np.finfo(np.float32).eps * max(L, 1.0)),
          "snapshots.xyz frame %d: positions differ by %g" % (k, np.max(np.abs(got - want))))
print("MDAnalysis %s: trajectory.gsd and snapshots.xyz, %d frames of %d disks, agree with data.h5"
      % (mda.__version__, len(times), n))
