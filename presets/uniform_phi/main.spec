# uniform_phi, group main: sweep SPEC (docs/sweep.md); quick.X replaces X under --quick
command = run
outputs = h5             # data.h5 only: no figure reads trajectory.gsd or the XYZ files
box = periodic
drive = uniform
# dt chosen so that q = 120 at N = 350, phi = 0.02, eta = 0.4 (the paper's measured q):
# q = 1/(dt x collision rate), collision rate 1.88 per unit time at h = 1 -> dt = 0.0044
# TC model with tc = 1e-5 (about 5e-5 mean free times): at low eta three disks can
# collapse (infinitely many collisions) between two heating steps, which stops a run;
# the collisions it makes elastic are counted in summary.json (tc_elastic_collisions),
# a fraction of order 1e-3 at eta = 0.1 and far less above.
tc = 1e-5
dt = 0.0044
equilibrate = 20
# replicas: each point is run as independent replicas (seeds derived from the point);
# the report quotes the mean and the standard error over them. The measure of one
# replica is the point's old measure / replicas, so the cost stays the same.
replicas = 4
quick.replicas = 2
measure = 500
quick.measure = 150
# Samples every quarter of a mean free time (the default is one): the tail beyond 4
# sigma_x holds ~2e-4 of the values, and at one sample per mean free time its count is
# Poisson-limited (~120 per replica of 1000 collisions per particle at eta = 0.4): over 8
# replicas its error was 2.2x that of sampling every heating step, at a quarter the same
# as every step (8.5e-6 against 7.6e-6, P = 1.8e-4) for 6% more CPU (docs/performance.md).
sample_free_times = 0.25
n = 350
phi = 0.02
eta = 0.8, 0.6, 0.4, 0.2, 0.1
