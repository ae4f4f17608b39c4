# rough_hcs, group dsmc: the Boltzmann equation's own T_rot/T_tr, a DSMC of the same
# collision rule (grains model, kernel = hard-disk, no heating: docs/model.md, "Boltzmann
# against Maxwellian"). The spins start at rest and T_rot/T_tr relaxes in about 9
# collisions per particle at beta = -0.5 (docs/theory.md), so 50 first; N = 20000: at
# N = 2000 one replica's window mean scatters by 1% (0.4% at 20000), for 0.3 s a run
# (quick: 10000, 0.6%).
command = model
kernel = hard-disk
H = 0
n = 20000
quick.n = 10000
eta = 0.9
inertia = 0.5
equilibrate = 50
measure = 100
quick.measure = 50
sample_every = 1
replicas = 4
quick.replicas = 2
beta = -0.5, 0, 0.5
