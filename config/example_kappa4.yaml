# A user's own sweep (the README's worked example): does a wider kernel, kappa = 4
# (about 50 neighbours instead of 28), shrink the potential viscosity eta_pot?
# Merged over config/config.yaml; outputs go to results/kappa4/ and reports/kappa4/.
#   snakemake --cores 2 --configfile config/example_kappa4.yaml
campaign: kappa4
title: "kappa = 4, N = 32^2, Ma 0.1: 200k steps per run"
quick_look: true
model:
  kappa: 4.0
mach: [0.1]
eta0: [1.0e-3, 1.0e-2, 0.1, 1.0]
shear:
  steps: 200000
snapshots:
  points: []
replicas:
  points: []
wave:
  mach: [0.1]
  eta0: [0.1, 1.0e-2]
figures:
  pdf_mach: 0.1
  pdf_eta0: [1.0e-3, 1.0e-2]
