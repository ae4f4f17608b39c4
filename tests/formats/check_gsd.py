"""Read DIR/trajectory.gsd with the gsd package (HOOMD schema) and compare every frame
with DIR/data.h5's snapshots (h5py) and DIR/summary.json. Exit 0 if all agree, else 1
with the first disagreement. With --close-frames, some frames must have no collision
between them (the rule that keeps configuration/step strictly increasing is exercised). Called by tests/unit/test_formats.c."""
import json
import sys

import gsd.fl
import gsd.hoomd
import h5py
import numpy as np

d = sys.argv[1]
summary = json.load(open(d + "/summary.json"))
p = summary["parameters"]
n = p["n"]
periodic = p["box"] == "periodic"
# the circle in a square of side 4R: no minimum image differs from the pair itself
L = p["size"] if periodic else 4.0 * p["size"]
eps = np.finfo(np.float32).eps
n2 = p.get("n2", 0)
species = np.array([0] * (n - n2) + [1] * n2)
mass = np.where(species == 1, p.get("mass2", 1.0), 1.0)
if n2:
    radius = np.where(species == 1, summary["species"][1]["radius"], summary["species"][0]["radius"])

with h5py.File(d + "/data.h5", "r") as h5:
    times = h5["snapshots/time"][...]
    state = h5["snapshots/state"][...].reshape(len(times), 4, n)
    image = h5["snapshots/image"][...].reshape(len(times), 2, n)
    ts_time = h5["timeseries/time"][...]
    ts_coll = h5["timeseries/collisions"][...]
    ts_heat = h5["timeseries/heatings"][...]
    # rough disks: the spins of every frame
    rough = p["beta"] > -1
    spins = h5["snapshots/spin"][...] if rough else None


def check(cond, what):
    if not cond:
        print("trajectory.gsd: " + what)
        sys.exit(1)


fl = gsd.fl.open(d + "/trajectory.gsd", "rb")
check(fl.schema == "hoomd" and tuple(fl.schema_version) == (1, 4), "schema %s %s" % (fl.schema, fl.schema_version))
check(fl.application.startswith("grains "), "application " + fl.application)
fl.close()

traj = gsd.hoomd.open(d + "/trajectory.gsd", "rb")
check(len(traj) == len(times), "%d frames, data.h5 has %d" % (len(traj), len(times)))
matched = 0
prev_step = prev_collisions = None
bumped = 0  # frames with no collision since the previous one
wrapped = False  # some image count not 0
for k, frame in enumerate(traj):
    c = frame.configuration
    check(c.dimensions == 2, "frame %d: dimensions %s" % (k, c.dimensions))
    # HOOMD 3 and freud read a 2D box by Lz = 0
    check(np.array_equal(c.box, np.array([L, L, 0, 0, 0, 0], dtype=np.float32)), "frame %d: box %s" % (k, c.box))
    check(frame.particles.N == n, "frame %d: N = %d" % (k, frame.particles.N))
    if n2 == 0:
        check(list(frame.particles.types) == ["disk"], "frame %d: types %s" % (k, frame.particles.types))
        check(np.all(frame.particles.diameter == np.float32(2 * summary["radius"])), "frame %d: diameter" % k)
    else:  # a mixture: the last n2 disks of type disk2, their mass and diameter
        check(list(frame.particles.types) == ["disk1", "disk2"], "frame %d: types %s" % (k, frame.particles.types))
        check(np.array_equal(frame.particles.typeid, species), "frame %d: typeid" % k)
        check(np.array_equal(frame.particles.mass, mass.astype(np.float32)), "frame %d: mass" % k)
        check(np.array_equal(frame.particles.diameter, (2 * radius).astype(np.float32)), "frame %d: diameter" % k)
    x, y, vx, vy = state[k]
    pos, vel = frame.particles.position, frame.particles.velocity
    check(pos.dtype == np.float32 and pos.shape == (n, 3), "frame %d: position %s %s" % (k, pos.dtype, pos.shape))
    # HOOMD convention: the box spans [-L/2, L/2) about 0
    half = np.float32(L / 2)
    check(np.all(pos[:, :2] >= -half) and np.all(pos[:, :2] < half), "frame %d: a position outside the box" % k)
    check(np.all(pos[:, 2] == 0) and np.all(vel[:, 2] == 0), "frame %d: z not 0" % k)
    shift = L / 2 if periodic else 0.0
    for got, want in ((pos[:, 0], x - shift), (pos[:, 1], y - shift)):
        diff = got.astype(np.float64) - want
        if periodic:
            diff -= L * np.round(diff / L)  # the same disk in another image
        check(np.max(np.abs(diff)) <= 2 * eps * L, "frame %d: positions differ by %g" % (k, np.max(np.abs(diff))))
    # HOOMD's particles/image: position + image * L is data.h5's unwrapped position
    if periodic:
        img = frame.particles.image
        check(img.shape == (n, 3) and img.dtype.kind == "i" and np.all(img[:, 2] == 0), "frame %d: image %s" % (k, img.shape))
        for a in range(2):
            got = pos[:, a].astype(np.float64) + L * img[:, a]
            want = state[k][a] + L * image[k][a] - shift
            check(np.max(np.abs(got - want)) <= 2 * eps * L,
                  "frame %d: unwrapped positions differ by %g" % (k, np.max(np.abs(got - want))))
        wrapped |= bool(np.any(img[:, :2] != 0))
    check(np.array_equal(vel[:, 0], vx.astype(np.float32)) and np.array_equal(vel[:, 1], vy.astype(np.float32)),
          "frame %d: velocities differ" % k)
    if rough:
        # HOOMD's angmom 2 q (0, L_body) with q = (1, 0, 0, 0): (0, 0, 0, 2 I w), I = inertia r^2
        I = p["inertia"] * summary["radius"] ** 2
        mi, am = traj[0].particles.moment_inertia, frame.particles.angmom
        check(mi.shape == (n, 3) and np.all(mi[:, :2] == 0) and np.all(mi[:, 2] == np.float32(I)), "frame %d: moment_inertia" % k)
        check(am.shape == (n, 4) and np.all(am[:, :3] == 0), "frame %d: angmom shape or x, y, z parts" % k)
        check(np.array_equal(am[:, 3], (2 * I * spins[k]).astype(np.float32)), "frame %d: angmom differs from the spins" % k)
        check(np.any(spins[k] != 0), "frame %d: every spin 0 (the test sees none)" % k)
    else:
        check(not np.any(frame.particles.angmom), "frame %d: angmom of smooth disks" % k)
    log = frame.log
    check(float(log["time"][0]) == times[k], "frame %d: log/time %r != %r" % (k, log["time"][0], times[k]))
    # T = sum m |v - v_cm|^2 / 2N, v_cm the mass-weighted mean (mass 1: one species)
    ux, uy = np.sum(mass * vx) / np.sum(mass), np.sum(mass * vy) / np.sum(mass)
    T = (np.sum(mass * (vx - ux) ** 2) + np.sum(mass * (vy - uy) ** 2)) / (2 * n)
    check(abs(float(log["temperature"][0]) - T) <= 1e-12 * T, "frame %d: log/temperature %r != %r" % (k, log["temperature"][0], T))
    step, collisions = int(c.step), int(log["collisions"][0])
    # the collision count, made strictly increasing (GSD readers expect it): max(collisions, previous + 1)
    want = collisions if k == 0 else max(collisions, prev_step + 1)
    check(step == want, "frame %d: step %d, wanted %d (log/collisions %d, previous step %s)"
          % (k, step, want, collisions, prev_step))
    prev_step = step
    if k > 0 and collisions == prev_collisions:
        bumped += 1
    prev_collisions = collisions
    # frames taken at a sample are in the time series (recorded at every sample in short runs)
    at = np.nonzero(ts_time == times[k])[0]
    if len(at):
        matched += 1
        check(collisions == ts_coll[at[0]], "frame %d: collisions %d, time series %d" % (k, collisions, ts_coll[at[0]]))
        check(int(log["heatings"][0]) == ts_heat[at[0]], "frame %d: heatings differ from the time series" % k)
    if not periodic:
        # every pair's minimum image in the 4R box is the pair itself: |d| < L/2
        d = pos[:, None, :2].astype(np.float64) - pos[None, :, :2]
        check(np.all(np.abs(d) < L / 2), "frame %d: a pair that the periodic box would wrap" % k)
        check(np.all(np.hypot(pos[:, 0], pos[:, 1]) <= p["size"] * (1 + 4 * eps)), "frame %d: a disk outside R" % k)
    if periodic:
        check("radius" not in log, "log/radius in a periodic box")
    else:
        check(float(log["radius"][0]) == p["size"], "frame %d: log/radius %r" % (k, log["radius"][0]))
last = traj[len(traj) - 1].log
check(int(last["heatings"][0]) >= ts_heat[-1] and int(last["collisions"][0]) >= ts_coll[-1], "final counters went back")
check(matched >= len(times) - 1, "only %d of %d frames found in the time series" % (matched, len(times)))
check(ts_heat[-1] > 0, "no heatings in the run: the heating log is not tested")
check(wrapped or not periodic, "no image count other than 0: particles/image is not tested")
steps = [int(f.configuration.step) for f in traj]
check(all(b > a for a, b in zip(steps, steps[1:])), "steps not strictly increasing: %s" % steps)
if len(sys.argv) > 2 and sys.argv[2] == "--close-frames":
    check(bumped > 0, "no two frames without a collision between them: the step rule is not tested")
print("trajectory.gsd: %d frames agree with data.h5 (%d without a collision since the previous)" % (len(times), bumped))
