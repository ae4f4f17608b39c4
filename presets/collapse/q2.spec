# collapse, group q2: sweep SPEC (docs/sweep.md); quick.X replaces X under --quick
command = run
box = circle
drive = wall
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
measure = 7500
quick.measure = 2000
eta = 0.8
[points]
n = 100, phi = 0.08
n = 200, phi = 0.04
n = 400, phi = 0.02
