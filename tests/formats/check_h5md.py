"""Check DIR/data.h5 against the required items of the H5MD 1.1 specification
(nongnu.org/h5md/h5md.html, version 1.1.0), element by element, and its H5MD
trajectory and observables against grains' own groups (snapshots/, timeseries/).
Exit 0 if all hold, else 1 naming the first item that does not. Called by
tests/unit/test_formats.c."""
import json
import sys

import h5py
import numpy as np

d = sys.argv[1]
summary = json.load(open(d + "/summary.json"))
p = summary["parameters"]
n = p["n"]
periodic = p["box"] == "periodic"


def check(cond, what):
    if not cond:
        print("data.h5 (H5MD): " + what)
        sys.exit(1)


def fixed_string(obj, name):
    """The attribute's value if it is a fixed-length string (H5MD's String), else None."""
    if name not in obj.attrs:
        return None
    t = obj.attrs.get_id(name).get_type()
    if not isinstance(t, h5py.h5t.TypeStringID) or t.is_variable_str():
        return None
    v = obj.attrs[name]
    return v.decode() if isinstance(v, bytes) else v


def is_integer(ds):
    return ds.dtype.kind in "iu"


def check_time_dependent(g, what, value_shape):
    """An element as a time-dependent group with explicit step and time storage."""
    check(isinstance(g, h5py.Group), what + " is not a group")
    for item in ("step", "value"):
        check(item in g and isinstance(g[item], h5py.Dataset), what + "/" + item + " missing")
    step, value = g["step"], g["value"]
    check(is_integer(step) and step.ndim == 1, what + "/step: not Integer[variable]")
    # H5MD 1.1, "Time-dependent data": step holds the integration steps at which value was
    # sampled, in increasing order, one per entry (a repeated step names two entries alike)
    check(np.all(np.diff(step[...].astype(np.int64)) > 0), what + "/step: not strictly increasing")
    check(value.shape[0] == step.shape[0], what + "/value: first dimension differs from step's")
    check(value.shape[1:] == value_shape, what + "/value: shape %s, expected [variable]%s" % (value.shape, value_shape))
    if "time" in g:
        time = g["time"]
        check(time.dtype.kind in "fiu" and time.ndim == 1 and time.shape == step.shape, what + "/time: shape or type")
        check(np.all(np.diff(time[...]) >= 0), what + "/time: not in increasing order")
        check(fixed_string(time, "unit") == "t", what + "/time: unit %r, expected 't'" % fixed_string(time, "unit"))
    return step[...], (g["time"][...] if "time" in g else None), value[...]


with h5py.File(d + "/data.h5", "r") as f:
    # ---- h5md metadata (the only mandatory root group) ----
    check("h5md" in f and isinstance(f["h5md"], h5py.Group), "no h5md group")
    h = f["h5md"]
    check("version" in h.attrs, "h5md: no version attribute")
    version = h.attrs["version"]
    check(version.dtype.kind in "iu" and version.shape == (2,), "h5md/version: not Integer[2]")
    check(list(version) == [1, 1], "h5md/version %s, expected [1, 1]" % list(version))
    check("author" in h and isinstance(h["author"], h5py.Group), "h5md/author: no group")
    check(fixed_string(h["author"], "name"), "h5md/author: name not a fixed-length string")
    check(h["author"].attrs.get_id("name").shape == (), "h5md/author/name: not scalar")
    check("creator" in h and isinstance(h["creator"], h5py.Group), "h5md/creator: no group")
    check(fixed_string(h["creator"], "name") == "grains", "h5md/creator/name")
    check(fixed_string(h["creator"], "version") == summary["grains_version"], "h5md/creator/version")

    # ---- particles: every subgroup has a box ----
    check("particles" in f and "all" in f["particles"], "no particles/all")
    for name, group in f["particles"].items():
        check("box" in group, "particles/%s: no box" % name)
    box = f["particles/all/box"]
    dim = box.attrs["dimension"]
    check(np.ndim(dim) == 0 and np.asarray(dim).dtype.kind in "iu" and int(dim) == 2, "box/dimension: not the Integer 2")
    t = box.attrs.get_id("boundary").get_type()
    check(isinstance(t, h5py.h5t.TypeStringID) and not t.is_variable_str(), "box/boundary: not fixed-length strings")
    boundary = [b.decode() if isinstance(b, bytes) else b for b in box.attrs["boundary"]]
    check(boundary == (["periodic"] * 2 if periodic else ["none"] * 2), "box/boundary %s" % boundary)
    L = p["size"] if periodic else 2 * p["size"]
    edges = box["edges"]  # time-independent cuboid box: a dataset of rank 1
    check(isinstance(edges, h5py.Dataset) and edges.shape == (2,) and edges.dtype.kind == "f", "box/edges: not Float[2]")
    check(np.array_equal(edges[...], [L, L]), "box/edges %s, expected %s" % (edges[...], [L, L]))

    check(fixed_string(edges, "unit") == "l", "box/edges: no unit 'l'")

    # ---- per-particle, time-independent elements: species, id, mass (H5MD names), radius ----
    a = f["particles/all"]
    for name, kind in (("species", "iu"), ("id", "iu"), ("mass", "f"), ("radius", "f")):
        check(name in a and isinstance(a[name], h5py.Dataset), "particles/all/%s: no dataset" % name)
        check(a[name].shape == (n,) and a[name].dtype.kind in kind, "particles/all/%s: shape %s dtype %s" %
              (name, a[name].shape, a[name].dtype))
    # a mixture (n2 > 0): the last n2 disks are species index 1, of mass mass2 and their own radius
    n2 = p.get("n2", 0)
    want_species = np.array([0] * (n - n2) + [1] * n2)
    want_mass = np.where(want_species == 1, p.get("mass2", 1.0), 1.0)
    if n2:
        radii = [o["radius"] for o in summary["species"]]
        want_radius = np.where(want_species == 1, radii[1], radii[0])
    else:
        want_radius = np.full(n, summary["radius"])
    check(np.array_equal(a["species"][...], want_species), "particles/all/species: not the run's species")
    check(np.array_equal(a["id"][...], np.arange(n)), "particles/all/id: not 0 .. n-1")
    check(np.array_equal(a["mass"][...], want_mass) and fixed_string(a["mass"], "unit") == "m", "particles/all/mass")
    check(np.array_equal(a["radius"][...], want_radius) and fixed_string(a["radius"], "unit") == "l",
          "particles/all/radius: not summary.json's radii in unit l")

    # ---- integer attributes are integers: the root's integer parameters, histogram counts ----
    for name in ("n", "max_snapshots"):
        v = f.attrs[name]
        check(np.asarray(v).dtype.kind in "iu" and int(v) == p[name], "root attribute %s = %r is not the integer %r"
              % (name, v, p[name]))
    try:  # usable as an index and a count (a float64 350.0 is neither)
        check(len(range(f.attrs["n"])) == n and list(range(n))[f.attrs["n"] - 1] == n - 1, "f.attrs['n']")
    except TypeError as e:
        check(False, "f.attrs['n'] cannot index: %s" % e)
    hist = f["velocity/histogram"]
    for name in ("nbins", "underflow", "overflow", "n"):
        check(np.asarray(hist.attrs[name]).dtype.kind in "iu", "velocity/histogram: attribute %s is not an integer" % name)
    check(int(hist.attrs["n"]) == int(hist[...].sum()) + int(hist.attrs["underflow"]) + int(hist.attrs["overflow"]),
          "velocity/histogram: n is not the counts' sum")

    pos_step, pos_time, pos = check_time_dependent(f["particles/all/position"], "particles/all/position", (n, 2))
    vel_step, vel_time, vel = check_time_dependent(f["particles/all/velocity"], "particles/all/velocity", (n, 2))
    # sampled at the same instants: step and time hard-linked (the same HDF5 objects)
    for item in ("step", "time"):
        check(f["particles/all/position/" + item].id == f["particles/all/velocity/" + item].id,
              "velocity/%s is not a hard link to position/%s" % (item, item))

    # ---- the same data as grains' own groups, which stay ----
    times = f["snapshots/time"][...]
    state = f["snapshots/state"][...].reshape(len(times), 4, n)
    check(np.array_equal(pos_time, times), "position/time differs from snapshots/time")
    check(np.array_equal(pos[:, :, 0], state[:, 0]) and np.array_equal(pos[:, :, 1], state[:, 1]),
          "position/value differs from snapshots/state")
    check(np.array_equal(vel[:, :, 0], state[:, 2]) and np.array_equal(vel[:, :, 1], state[:, 3]),
          "velocity/value differs from snapshots/state")
    # ---- image (periodic box): Integer counts, position + image * edges unwrapped ----
    check(("image" in a) == periodic, "particles/all/image %s in a %s box" % ("present" if "image" in a else "missing",
                                                                              p["box"]))
    if periodic:
        img_step, img_time, img = check_time_dependent(a["image"], "particles/all/image", (n, 2))
        check(is_integer(a["image/value"]), "particles/all/image/value: not Integer")
        for item in ("step", "time"):
            check(a["image/" + item].id == a["position/" + item].id, "image/%s is not a hard link to position/%s" % (item, item))
        own = f["snapshots/image"][...].reshape(len(times), 2, n)
        check(np.array_equal(img[:, :, 0], own[:, 0]) and np.array_equal(img[:, :, 1], own[:, 1]),
              "image/value differs from snapshots/image")
        check(np.any(img != 0), "no disk ever wrapped: the image counts are not tested")
        unwrapped = pos + L * img
        vmax = np.max(np.hypot(vel[:, :, 0], vel[:, :, 1]))
        if vmax * np.max(np.diff(times)) < L / 8:  # close frames: no disk moves L / 4 between two
            jump = np.max(np.abs(np.diff(unwrapped, axis=0)))
            check(jump < L / 4, "the unwrapped positions jump by %g between frames (L = %g)" % (jump, L))
    ts = {k: f["timeseries/" + k][...] for k in ("time", "energy", "collisions", "heatings")}
    check(fixed_string(f["particles/all/position/value"], "unit") == "l", "position/value: unit")
    check(fixed_string(f["particles/all/velocity/value"], "unit") == "l t-1", "velocity/value: unit")
    # rough disks: the spins as grains' own time-dependent element, [frames][n], sampled with the positions
    if p["beta"] > -1:
        av_step, av_time, av = check_time_dependent(f["particles/all/angular_velocity"],
                                                    "particles/all/angular_velocity", (n,))
        for item in ("step", "time"):
            check(f["particles/all/position/" + item].id == f["particles/all/angular_velocity/" + item].id,
                  "angular_velocity/%s is not a hard link to position/%s" % (item, item))
        check(np.array_equal(av, f["snapshots/spin"][...]) and np.any(av != 0),
              "angular_velocity/value differs from snapshots/spin (or is all 0)")
        check(fixed_string(f["particles/all/angular_velocity/value"], "unit") == "t-1", "angular_velocity/value: unit")
    else:
        check("angular_velocity" not in f["particles/all"], "angular_velocity of smooth disks")

    def raised(collisions):
        """The collision counts, raised to strictly increasing steps: max(c_k, step_{k-1} + 1)."""
        out = []
        for c in collisions:
            out.append(int(c) if not out or c > out[-1] else out[-1] + 1)
        return np.array(out, dtype=np.int64)

    found = 0
    frame_collisions = np.zeros(len(times), dtype=np.int64)
    for k, t in enumerate(times):  # the collision count at the frame, from the time series
        at = np.nonzero(ts["time"] == t)[0]
        if len(at):
            found += 1
            frame_collisions[k] = ts["collisions"][at[0]]
        else:  # the final state, after the last sample: at least the last count
            check(k == len(times) - 1, "snapshot frame %d not found in the time series" % k)
            frame_collisions[k] = max(ts["collisions"][-1], pos_step[k])
    check(found >= len(times) - 1, "snapshot frames not found in the time series")
    check(np.array_equal(pos_step[:found], raised(frame_collisions)[:found]),
          "position/step is not the collision count raised to strictly increasing")

    # ---- observables: time series ----
    check("observables" in f, "no observables group")
    for name, src in (("kinetic_energy", "energy"), ("collisions", "collisions"), ("heatings", "heatings")):
        step, time, value = check_time_dependent(f["observables/" + name], "observables/" + name, ())
        check(np.array_equal(value, ts[src]), "observables/%s/value differs from timeseries/%s" % (name, src))
        check(np.array_equal(time, ts["time"]), "observables/%s/time differs from timeseries/time" % name)
        check(np.array_equal(step, raised(ts["collisions"])),
              "observables/%s/step is not the collision count raised to strictly increasing" % name)
    check(fixed_string(f["observables/kinetic_energy/value"], "unit") == "m l+2 t-2", "kinetic_energy/value: unit")
    # no data stored twice: the H5MD names are hard links to grains' own datasets
    for a, b in (("observables/kinetic_energy/value", "timeseries/energy"), ("observables/kinetic_energy/time", "timeseries/time"),
                 ("observables/collisions/value", "timeseries/collisions"),
                 ("observables/heatings/value", "timeseries/heatings"), ("particles/all/position/time", "snapshots/time")):
        check(f[a].id == f[b].id, "%s is a copy of %s, not a link to it" % (a, b))
    check(ts["heatings"][-1] > 0, "no heatings: the heatings observable is not tested")
print("data.h5: H5MD 1.1 items present and equal to grains' groups")
