# collapse, group q1: sweep SPEC (docs/sweep.md); quick.X replaces X under --quick
command = run
outputs = h5             # data.h5 only: no figure reads trajectory.gsd or the XYZ files
box = circle
drive = wall
# The wall kick. The paper: "Heating occurs by adding a random amount of velocity to
# v_perp. Then after collision with the boundary one has: v' = v - 2 v_perp + sqrt(h) f(t)"
# (f as in uniform heating: components uniform on [-1/2, 1/2]). The text and the
# equation admit several readings (wall_kick; docs/reproduce.md has each rule and its q).
# One reading for every wall figure, chosen before any tail was looked at by the one
# quantity the paper states for the drive itself, q (0.08, 1.3, 0.13 at its three quoted
# points): normal-reheat, the only reading with a steady state that gives all three
# within 12%. After the reflection ("v - 2 v_perp") sqrt(h) f_n is added along the normal
# ("adding a random amount of velocity to v_perp"); a result pointing out of the box
# meets the wall again at once and is reflected and kicked again, each kick a heating.
wall_kick = normal-reheat
# The paper: "we give each particle a small, uniformly distributed velocity to enable
# particles to reach the boundary". Small, so the gas starts without the rotation that
# random velocities carry and that collisions, the wall and the radial kick conserve;
# we keep <v^2>/2 = 1 (sample_dt's auto value depends on it) and remove that rotation.
init_angular_momentum = zero
# TC model with tc = 1e-5 (well below 1e-3 mean free times here): dense, clustered
# states of strongly inelastic disks can collapse (infinitely many collisions in finite
# time), which stops a run; the collisions it makes elastic are counted in summary.json
# (tc_elastic_collisions).
tc = 1e-5
equilibrate = 100
# replicas: each point is run as independent replicas (seeds derived from the point);
# the report quotes the mean and the standard error over them. The measure of one
# replica is the point's old measure / replicas, so the cost stays the same.
replicas = 4
quick.replicas = 2
# The q1 points are read for q only (collapse_q_*, q_law_exponent; the panel's
# transforms are the figure's), and q's error over replicas is ~1/200 of the +-10%
# the rows allow: these runs are at a quarter of the other wall groups' length. At
# N phi = 0.1 a collision costs ~25 engine events (mostly cell crossings of long free
# flights), so N = 800 at 7500 was about a fifth of the full run's CPU.
measure = 2000
quick.measure = 500
eta = 0.8
[points]
n = 100, phi = 1e-3
n = 200, phi = 5e-4
n = 800, phi = 1.25e-4
