# mixture_hcs, group dsmc: the Boltzmann equation's T1/T2, a DSMC of the same mixture
# (grains model, kernel = hard-disk, no heating; docs/model.md). Both species start with
# the same velocities (T2 = 4 T1) and the heavy one relaxes slowly: 50 collisions per
# particle first; N = 20000 for a small scatter of each replica's window mean.
command = model
kernel = hard-disk
H = 0
n = 20000
n2 = 10000
mass2 = 4
eta = 0.9
equilibrate = 50
measure = 60
quick.measure = 30
sample_every = 1
replicas = 4
quick.replicas = 2
