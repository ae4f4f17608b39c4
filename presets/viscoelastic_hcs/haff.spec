# viscoelastic_hcs, group haff: the same box with a constant restitution (Haff's
# T ~ t^-2), the reference the viscoelastic law departs from.
command = run
outputs = h5
n = 1000
phi = 0.05
eta = 0.9
equilibrate = 0
measure = 300
quick.measure = 100
replicas = 4
quick.replicas = 2
