# The paper's campaign in 3D (beyond the paper, docs/3d.md), merged over
# config/config.yaml: a cubic box, the flow along x, the gradient along y, z periodic.
#   snakemake --profile profiles/slurm --configfile config/3d.yaml
# N = 16^3 at kappa = 2 (about 33 neighbours inside h, as the paper's 28 in 2D; L/h = 8),
# the paper's 12 eta0 at Ma 0.1 and 3, runs of 1.1e6 steps and their dt/2 repeats: a
# calm run takes about 1,430 core-s (24 min on one core), a kinetic one 2 to 3 times that,
# and the campaign 16 to 27 core-hours (docs/3d.md): a cluster's job. No field snapshots
# and no waves (2D only).
campaign: 3d
title: "3D: N = 16^3, kappa = 2"
model:
  dimension: 3
  n_side: 16
  kappa: 2.0
snapshots:
  points: []
wave:
  eta0: []
