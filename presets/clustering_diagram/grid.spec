# clustering_diagram, group grid: sweep SPEC (docs/sweep.md); quick.X replaces X under --quick
command = run
box = circle
drive = wall
# TC model with tc = 1e-5 (well below 1e-3 mean free times here): dense, clustered
# states of strongly inelastic disks can collapse (infinitely many collisions in finite
# time), which stops a run; the collisions it makes elastic are counted in summary.json
# (tc_elastic_collisions).
tc = 1e-5
equilibrate = 100
measure = 5000
quick.measure = 1000
n = 350
# the paper's range, dense enough near its boundary (eta = 0.75 ... 0.85 at phi = 0.1)
phi = 0.01, 0.02, 0.05, 0.1, 0.15, 0.2
eta = 0.4, 0.5, 0.6, 0.7, 0.75, 0.8, 0.85, 0.9, 0.95
quick.phi = 0.02, 0.05, 0.1, 0.2
quick.eta = 0.5, 0.7, 0.8, 0.9
