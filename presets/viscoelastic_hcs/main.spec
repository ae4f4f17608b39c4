# viscoelastic_hcs, group main: free cooling with the restitution of viscoelastic disks,
# e(g) = 1 - delta g^(1/5) + (3/5) delta^2 g^(2/5) (g in units of the initial sqrt(T0);
# docs/theory.md, "Viscoelastic restitution"), delta = 0.05, N = 1000, phi = 0.05, 300
# collisions per disk from the start: issue 26's goal, T ~ t^(-5/3) over the last decade.
command = run
outputs = h5
n = 1000
phi = 0.05
restitution_law = viscoelastic
viscoelastic_delta = 0.05
equilibrate = 0
measure = 300
replicas = 4
quick.replicas = 2
