# Scheme study (beyond the paper): which SPH scheme has the smallest implicit viscosity at
# this resolution? The paper's measurement applied to other kernels, viscous forces and
# densities at N = 32^2, kappa = 3 (about 28 neighbours): the paper's model (Lucy, Eq. 5,
# summation), three other kernels with Eq. 5, three other viscous forces with the Lucy
# kernel, and the paper's model with the continuity density. Merged over
# config/config.yaml; outputs in results/schemes/ and reports/schemes/ (fig_schemes).
# Monaghan's artificial viscosity takes alpha = 16 eta0 / (rho0 c_s h): 0.17 and 1.7 at
# Ma 0.1, 5.1 and 51 at Ma 3 (far above the usual alpha <= 1, and its viscous time-step
# limit makes the run at Ma 3, eta0 = 0.1 cover an eighth of the others' strain).
#   snakemake --cores 2 --configfile config/schemes.yaml
# Each scheme relaxes its own prerun per Mach number. Cost: 8 schemes x 2 Mach x 2 eta0
# runs of 200k steps, and the paper model's 4 again at dt/2 (200k steps on from the end of
# the run at dt): 36 runs of about 3 min on one core, about 1 hour on 2 cores.
campaign: schemes
title: "SPH schemes: N = 32^2, kappa = 3, 200k steps per run"
quick_look: true
mach: [0.1, 3.0]
eta0: [1.0e-2, 0.1]
shear:
  steps: 200000
schemes:
  models:
    - {kernel: cubic, viscous_force: espanol-revenga}
    - {kernel: quintic, viscous_force: espanol-revenga}
    - {kernel: wendland-c2, viscous_force: espanol-revenga}
    - {kernel: lucy, viscous_force: espanol-revenga-3d}
    - {kernel: lucy, viscous_force: morris}
    - {kernel: lucy, viscous_force: monaghan}
    - {kernel: lucy, viscous_force: espanol-revenga, density: continuity}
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
figures:
  pdf_mach: 3.0
  pdf_eta0: [1.0e-2, 0.1]
