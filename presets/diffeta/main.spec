# diffeta, group main: sweep SPEC (docs/sweep.md); quick.X replaces X under --quick
command = model
n = 500
equilibrate = 200
sample_every = 1
# replicas: each point is run as independent replicas (seeds derived from the point);
# the report quotes the mean and the standard error over them. The measure of one
# replica is the point's old measure / replicas, so the cost stays the same.
replicas = 4
quick.replicas = 2
measure = 50000
quick.measure = 10000
H = 1
C = 20
eta = 0.9, 0.7, 0.5, 0.3, 0.1
