# diffeta, group main: sweep SPEC (docs/sweep.md); quick.X replaces X under --quick
command = model
n = 500
equilibrate = 200
sample_every = 1
measure = 200000
quick.measure = 20000
H = 1
C = 20
eta = 0.9, 0.7, 0.5, 0.3, 0.1
