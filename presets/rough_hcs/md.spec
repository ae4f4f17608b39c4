# rough_hcs, group md: sweep SPEC (docs/sweep.md); quick.X replaces X under --quick.
# Free cooling of rough disks (beta > -1: tangential restitution, inertia I/(m r^2) = 1/2),
# N = 2000, phi = 0.05, eta = 0.9: issue 26's goal. The homogeneous cooling state of this
# box is unstable to shear modes after about 20 collisions per disk (vortices whose flow
# energy counts in T_tr: docs/theory.md, "Rough disks in the engine"), so each run starts
# at the Maxwellian ratio and measures
# collisions 10 to 20 per disk, before the instability (the ratio relaxes in about 9
# collisions per disk at beta = -0.5: docs/theory.md).
command = run
outputs = h5
n = 2000
phi = 0.05
eta = 0.9
inertia = 0.5
equilibrate = 10
measure = 10
sample_free_times = 0.25
# runs are cheap (about 0.05 s each) and one replica's ratio scatters by 2-3%: many
# replicas, the error is their spread (s.e. 0.5% full, 0.8% quick)
replicas = 32
quick.replicas = 12
[points]
beta = -0.5, init_rotational_temperature = 0.2528
beta = 0, init_rotational_temperature = 0.4695
beta = 0.5, init_rotational_temperature = 0.7904
