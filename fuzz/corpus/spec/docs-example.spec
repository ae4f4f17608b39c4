# Figure 3: q dependence, 4 replicas per point
command = run            # run (default) or model
replicas = 4             # independent runs per point (default 1)
seed = 2024              # the sweep seed (default 1)
analyze = yes            # run `grains analyze` on each run (default yes)

n = 350                  # a base parameter (one value)
drive = uniform
eta = 0.4, 0.6, 0.8      # a list
phi = 0.01:0.05:0.02     # an inclusive range: 0.01, 0.03, 0.05

[points]                 # optional: explicit points
n = 100, phi = 1e-3
n = 1000, phi = 1e-2
