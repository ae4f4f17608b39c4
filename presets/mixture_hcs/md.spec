# mixture_hcs, group md: free cooling of a binary mixture of smooth disks, N = 2000 of
# which n2 = 1000 have mass2 = 4 (equal sizes), phi = 0.05, eta = 0.9: issue 26's goal.
# The box is unstable to shear after ~30 collisions per disk (a flow adds m_s u^2 to
# each species' temperature): collisions 10 to 30 per disk (docs/theory.md, "Mixtures").
command = run
outputs = h5
n = 2000
n2 = 1000
mass2 = 4
size2 = 1
phi = 0.05
eta = 0.9
equilibrate = 10
measure = 20
replicas = 8
quick.replicas = 4
