# profile_phi, group main: sweep SPEC (docs/sweep.md); quick.X replaces X under --quick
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
# TC model with tc = 1e-5 (well below 1e-3 mean free times): strongly inelastic disks
# can collapse (infinitely many collisions in finite time; seen here at eta <= 0.5),
# which stops a run; the collisions it makes elastic are counted in summary.json
# (tc_elastic_collisions).
tc = 1e-5
equilibrate = 100
# replicas: each point is run as independent replicas (seeds derived from the point);
# the report quotes the mean and the standard error over them. The measure of one
# replica is the point's old measure / replicas, so the cost stays the same.
replicas = 4
quick.replicas = 2
measure = 7500
# quick: the full run's replicas 0 and 1. The alpha_1 rows' estimator depends on the run
# length (the fitted range grows with it): at 2000 collisions per particle the two-regime
# alpha_1 of ring 0.4-0.6 is 0.02-0.07 lower than at 7500 (eta = 0.6: 1.57 against 1.64),
# so a quick run of 2000 judged them on shorter runs than the full run's. profile_phi
# shares these points (phi = 0.02) and keeps the same measure so the runs are shared.
quick.measure = 7500
n = 350
phi = 0.02
eta = 0.9, 0.8, 0.7, 0.6, 0.5, 0.4
