# Quick look, what to run first: Fig. 1's shape in under five minutes on 2 cores, merged
# over config/config.yaml:
#   snakemake --cores 2 --configfile config/quick.yaml      (make quick)
# The paper's model (N = 32^2, kappa = 3) at 6 of its 12 eta0, one or two a decade, both
# Mach numbers, runs of 60k steps (the kinetic regime at Ma 3, eta0 = 1e-4, takes about
# that long to build up, so shorter runs would miss the transition), each repeated at dt/2
# until its check is decided (at most 30k steps, a quarter of the run's time); no waves
# and no studies. The statistics are far from the paper's (60k instead of 1.1e6 steps):
# every figure, caption and the findings say so.
campaign: quick
title: "Quick look: N = 32^2, kappa = 3, 60k steps per run"
quick_look: true
eta0: [1.0e-5, 1.0e-4, 2.0e-4, 1.0e-3, 1.0e-2, 1.0]
shear:
  steps: 60000
  sample_every: 100
  accel_every: 500
timestep_check:
  steps: 30000
snapshots:
  count: 2
wave:
  eta0: []
figures:
  pdf_eta0: [1.0e-5, 1.0e-4, 1.0e-3, 1.0e-2]
