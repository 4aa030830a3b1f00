# Replica study: independent relaxations (seeds 2 and 3 beside the grid's seed 1) of the
# points near the Ma 3 transition and at Ma 3, eta0 = 1; the spread of their means checks
# the runs' blocking errors (findings: "the blocking errors match the spread of
# independent replicas"). Merged over config/config.yaml; outputs in results/replicas/.
#   snakemake --cores 2 --configfile config/replicas.yaml      (part of make studies)
# 3 points x 3 seeds of 1.1e6 steps, 3 of them in the kinetic regime, and the repeats at
# dt/2 of the seed-1 runs.
campaign: replicas
title: "Replica study: Ma 3, eta0 = 1e-4, 2e-4 and 1, seeds 1-3, 1.1e6 steps"
mach: [3.0]
eta0: [1.0e-4, 2.0e-4, 1.0]
replicas:
  seeds: [2, 3]
  points:
    - {mach: 3.0, eta0: 1.0e-4}
    - {mach: 3.0, eta0: 2.0e-4}
    - {mach: 3.0, eta0: 1.0}
snapshots:
  points: []
wave:
  mach: [3.0]
  eta0: []
figures:
  pdf_mach: 3.0
  pdf_eta0: [1.0e-4, 2.0e-4, 1.0]
