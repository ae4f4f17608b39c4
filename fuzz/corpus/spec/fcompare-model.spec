# fcompare, group model: sweep SPEC (docs/sweep.md); quick.X replaces X under --quick
command = model
n = 350
equilibrate = 200
sample_every = 1
measure = 200000
quick.measure = 20000
eta = 0.4
[points]
q = @sim_uniform{}:q
q = @sim_wall{}:q
q = @sim_twopoint{}:q
