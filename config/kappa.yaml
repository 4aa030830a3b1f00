# Resolution study (issue: eta_pot against kappa): the potential viscosity should tend to
# zero as the kernel support h = kappa dx grows at fixed N (paper, Sec. IV), while
# eta_diss stays at eta0. Merged over config/config.yaml; outputs in results/kappa/.
#   snakemake --cores 2 --configfile config/kappa.yaml
# The main grid is cut to Ma 0.1 and three eta0 so that the study dominates the cost:
# 6 kappa x 2 eta0 runs of 1.1e6 steps, the cost of a run growing as kappa^2
# (about 7.5 min at kappa = 3 on one core), and the main grid: about 2 hours on 2 cores.
campaign: kappa
title: "Resolution study: N = 32^2, Ma 0.1, kappa = 2.5 ... 6, 1.1e6 steps"
mach: [0.1]
eta0: [1.0e-3, 1.0e-2, 0.1]
snapshots:
  points: []
replicas:
  points: []
wave:
  mach: [0.1]
  eta0: []
resolution:
  kappa: [2.5, 3.0, 3.5, 4.0, 5.0, 6.0]
  mach: [0.1]
  eta0: [1.0e-2, 0.1]
figures:
  pdf_mach: 0.1
  pdf_eta0: [1.0e-3, 1.0e-2, 0.1]
