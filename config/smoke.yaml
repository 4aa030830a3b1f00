# Smoke test for CI: tiny system, 2 eta0 x 2 Mach, 2000 steps, every study and one other
# SPH scheme (a few minutes with compile).
# Merged over config/config.yaml: snakemake --cores 2 --configfile config/smoke.yaml
campaign: smoke
title: "Smoke test: N = 16^2, 2000 steps (checks the plumbing, not the physics)"
quick_look: true
model:
  n_side: 16
mach: [0.1, 3.0]
eta0: [1.0e-4, 1.0e-2]
relax:
  max_steps: 50000
shear:
  steps: 2000
  sample_every: 20
  accel_every: 100
replicas:
  seeds: [2, 3]
  points:
    - {mach: 0.1, eta0: 1.0e-2}
snapshots:
  points:
    - {mach: 3.0, eta0: 1.0e-4}
    - {mach: 3.0, eta0: 1.0e-2}
  count: 2
wave:
  mach: [0.1]
  eta0: [0.1, 1.0e-2]
  max_steps: 2000
resolution:
  kappa: [3.0, 4.0]
  mach: [0.1]
  eta0: [1.0e-2]
size:
  n_side: [12, 16]
  mach: [0.1]
  eta0: [1.0e-2]
figures:
  pdf_eta0: [1.0e-4, 1.0e-2]
schemes:
  models:
    - {kernel: cubic, viscous_force: morris, density: continuity}
  mach: [0.1]
  eta0: [1.0e-2]
