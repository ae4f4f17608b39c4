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
measure = 30000
quick.measure = 4000
eta = 0.8
[points]
n = 100, phi = 0.08
n = 200, phi = 0.04
n = 400, phi = 0.02
