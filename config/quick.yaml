# Quick look: the paper's grid and figures with short runs, merged over config/config.yaml:
#   snakemake --cores 2 --configfile config/quick.yaml
# 48 runs of 60k steps and 6 of the resolution study (the kinetic regime at Ma 3,
# eta0 = 1e-4, takes about 60k steps to build up, so shorter runs would miss the
# transition); the dt/2 runs continue from the end of the runs at dt for 60k steps. Wall time on 2 cores: see the README. The statistics are far from the paper's (60k instead of 1.1e6 steps):
# every figure and caption says so.
campaign: quick
title: "Quick look: N = 32^2, kappa = 3, 60k steps per run"
quick_look: true
shear:
  steps: 60000
  sample_every: 100
  accel_every: 500
snapshots:
  count: 2
