# Size study (the paper: eta_kin "very weakly dependent on both number of particles N and
# average number of neighbors" for eta0 in [1e-2, 1]): the runs again at N = 16^2, 32^2
# and 64^2 at fixed kappa = 3. Merged over config/config.yaml; outputs in results/size/.
#   snakemake --cores 2 --configfile config/size.yaml
# The main grid is cut to two points per Mach, and the study adds N = 16^2 and 64^2 at
# both: a 64^2 run costs 4 times a 32^2 one (about 30 min of 1.1e6 steps on one core at
# Ma 0.1), so 4 of those, 4 at 16^2 and the main grid's 8: about 2 hours on 2 cores
# (projected).
campaign: size
title: "Size study: N = 16^2, 32^2, 64^2, kappa = 3, 1.1e6 steps"
mach: [0.1, 3.0]
eta0: [1.0e-2, 0.1]
snapshots:
  points: []
replicas:
  points: []
wave:
  mach: [0.1]
  eta0: []
resolution:
  kappa: []
size:
  n_side: [16, 32, 64]
  mach: [0.1, 3.0]
  eta0: [1.0e-2, 0.1]
figures:
  pdf_mach: 3.0
  pdf_eta0: [1.0e-2, 0.1]
