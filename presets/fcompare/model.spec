# fcompare, group model: sweep SPEC (docs/sweep.md); quick.X replaces X under --quick
command = model
n = 350
equilibrate = 200
sample_every = 1
# replicas: each point is run as independent replicas (seeds derived from the point);
# the report quotes the mean and the standard error over them. The measure of one
# replica is the point's old measure / replicas, so the cost stays the same.
replicas = 4
quick.replicas = 2
measure = 50000
quick.measure = 10000
eta = 0.4
[points]
q = @sim_uniform{}:q
q = @sim_wall{}:q
q = @sim_twopoint{}:q
