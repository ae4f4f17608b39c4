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
# These runs feed the figure only (model_vs_sim is not evaluated): 12500 (quick 2500)
# collisions per particle give the model 25x (quick 17x) the collisions of the
# sim_uniform runs drawn beside it. At q = 121 a pair collision costs 242 kicks: at
# 50000 (quick 10000) the two q = 121 points were ~15% (quick 8%) of the run's CPU.
measure = 12500
quick.measure = 2500
eta = 0.4
[points]
q = @sim_uniform{}:q
q = @sim_wall{}:q
q = @sim_twopoint{}:q
