# mixture_driven, group main: the mixture of mixture_hcs under the paper's uniform
# white-noise drive, kicks equal in velocity (every disk's velocity diffuses alike) or in
# momentum (one random force for every disk): Barrat & Trizac, Granular Matter 4, 57
# (2002); docs/theory.md, "Mixtures".
command = run
outputs = h5
n = 2000
n2 = 1000
mass2 = 4
size2 = 1
phi = 0.05
eta = 0.9
drive = uniform
# dt: q = heatings/(2 collisions) about 20 (white noise: many kicks per collision; the
# default dt gives q ~ 2000 and 100 times the cost); the heavy species relaxes slowly
# under momentum kicks, so 40 collisions per disk first
dt = 0.005
equilibrate = 40
measure = 50
quick.measure = 20
replicas = 4
quick.replicas = 2
kicks = velocity, momentum
