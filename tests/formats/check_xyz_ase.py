"""Read DIR/snapshots.xyz and DIR/snapshot.xyz with ASE (ase.io.read, extended XYZ) and
compare every frame with DIR/data.h5's snapshots: positions, velocities, ids, cell and
periodic boundaries. Exit 0 if all agree, else 1 with the first disagreement. Called
by tests/unit/test_formats.c."""
import json
import sys

import ase.io
import h5py
import numpy as np

d = sys.argv[1]
summary = json.load(open(d + "/summary.json"))
p = summary["parameters"]
n = p["n"]
periodic = p["box"] == "periodic"
L = p["size"] if periodic else 2.0 * p["size"]


def check(cond, what):
    if not cond:
        print("snapshots.xyz (ASE): " + what)
        sys.exit(1)


with h5py.File(d + "/data.h5", "r") as h5:
    times = h5["snapshots/time"][...]
    state = h5["snapshots/state"][...].reshape(len(times), 4, n)

frames = ase.io.read(d + "/snapshots.xyz", index=":")
check(len(frames) == len(times), "%d frames, data.h5 has %d" % (len(frames), len(times)))
last = ase.io.read(d + "/snapshot.xyz", index=":")
check(len(last) == 1, "snapshot.xyz holds %d frames" % len(last))
for k, atoms in enumerate(frames + last):
    j = k if k < len(frames) else len(times) - 1
    x, y, vx, vy = state[j]
    check(len(atoms) == n, "frame %d: %d disks" % (k, len(atoms)))
    check(np.array_equal(atoms.cell.array, np.diag([L, L, 1.0])), "frame %d: cell %s" % (k, atoms.cell.array))
    check(list(atoms.pbc) == ([True, True, False] if periodic else [False] * 3), "frame %d: pbc %s" % (k, atoms.pbc))
    pos = atoms.get_positions()
    # written with 17 significant digits: the same doubles
    check(np.array_equal(pos[:, 0], x) and np.array_equal(pos[:, 1], y) and np.all(pos[:, 2] == 0),
          "frame %d: positions differ from data.h5" % k)
    velo = atoms.arrays["velo"]
    check(np.array_equal(velo[:, 0], vx) and np.array_equal(velo[:, 1], vy), "frame %d: velocities differ" % k)
    # ASE's own velocities (momenta / masses; mass 1), as a user of ASE reads them
    v = atoms.get_velocities()
    check(np.array_equal(atoms.get_masses(), np.ones(n)), "frame %d: masses %s" % (k, atoms.get_masses()[:3]))
    check(np.any(v != 0) and np.array_equal(v[:, 0], vx) and np.array_equal(v[:, 1], vy) and np.all(v[:, 2] == 0),
          "frame %d: get_velocities() differs from data.h5" % k)
    check(np.array_equal(atoms.arrays["id"], np.arange(n)), "frame %d: id is not 0..n-1" % k)
    n2 = summary["parameters"].get("n2", 0)
    want = summary["radius"] if n2 == 0 else np.array([summary["species"][0]["radius"]] * (len(atoms) - n2) +
                                                      [summary["species"][1]["radius"]] * n2)
    check(np.all(atoms.arrays["radius"] == want), "frame %d: radius" % k)
    check(atoms.info["Time"] == times[j], "frame %d: Time %r != %r" % (k, atoms.info["Time"], times[j]))
    check(set(atoms.get_chemical_symbols()) == {"X"}, "frame %d: species" % k)
print("snapshots.xyz: %d frames read by ASE agree with data.h5" % len(frames))
