# Quick look in 3D (beyond the paper, docs/3d.md): Fig. 1's sweep in a cubic box on 2
# cores, merged over config/config.yaml:
#   snakemake --cores 2 --configfile config/3d-quick.yaml      (make quick-3d)
# N = 12^3 at kappa = 2 (about 33 neighbours inside h, as the paper's 28 in 2D; L/h = 6),
# the quick look's 6 eta0 at both Mach numbers, runs of 60k steps each repeated at dt/2
# until its check is decided (at most 30k steps). No field snapshots and no waves (2D
# only). Far from the paper's statistics: every figure, caption and the findings say so.
campaign: 3d-quick
title: "3D quick look: N = 12^3, kappa = 2, 60k steps per run"
quick_look: true
model:
  dimension: 3
  n_side: 12
  kappa: 2.0
eta0: [1.0e-5, 1.0e-4, 2.0e-4, 1.0e-3, 1.0e-2, 1.0]
shear:
  steps: 60000
  sample_every: 100
  accel_every: 500
timestep_check:
  steps: 30000
snapshots:
  points: []
wave:
  eta0: []
figures:
  pdf_eta0: [1.0e-5, 1.0e-4, 1.0e-3, 1.0e-2]
