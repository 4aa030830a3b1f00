# Smoke test of the 3D campaign for CI, through profiles/slurm (tests/test_slurm.py): N = 8^3
# at kappa = 2, 2 eta0 x 2 Mach, 2000 steps; no snapshots, no waves (2D only), no studies.
# Merged over config/config.yaml: snakemake --cores 2 --configfile config/smoke-3d.yaml
campaign: smoke-3d
title: "3D smoke test: N = 8^3, 2000 steps (checks the plumbing, not the physics)"
quick_look: true
model:
  dimension: 3
  n_side: 8
  kappa: 2.0
mach: [0.1, 3.0]
eta0: [1.0e-4, 1.0e-2]
relax:
  max_steps: 50000
shear:
  steps: 2000
  sample_every: 20
  accel_every: 100
snapshots:
  points: []
wave:
  eta0: []
figures:
  pdf_eta0: [1.0e-4, 1.0e-2]
