# Quick look: the paper's grid and figures with short runs (about 10 minutes on 2 cores:
# 48 runs; the 10 in the kinetic regime, Ma 3 and eta0 <= 3e-4, take 4-5 times longer).
# Merged over config/config.yaml: snakemake --cores 2 --configfile config/quick.yaml
# The statistics are far from the paper's (25k instead of 1.1e6 steps): every figure
# and caption says so.
campaign: quick
title: "Quick look: N = 32^2, kappa = 3, 25k steps per run"
quick_look: true
shear:
  steps: 25000
  sample_every: 50
  accel_every: 500
snapshots:
  count: 2
