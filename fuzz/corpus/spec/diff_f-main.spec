# diff_f, group main: sweep SPEC (docs/sweep.md); quick.X replaces X under --quick
command = model
n = 500
equilibrate = 200
sample_every = 1
measure = 200000
quick.measure = 20000
eta = 0.4
[points]
H = 100, C = 1
H = 10, C = 1
H = 2, C = 1
H = 1, C = 1
H = 1, C = 10
H = 1, C = 100
H = 1, C = 1000
