# The paper's campaign (Ellero, Espanol & Adams, PRE 82, 046702, 2010, Sec. IV) and the
# default. Every key is described in workflow/schemas/config.schema.yaml.
# Numbers in exponent form need a dot in YAML: 1.0e-5, not 1e-5.
# Cost: 2 Mach x 12 eta0 = 24 runs of 1.1e6 steps at N = 1024 (2.5-3 min a million steps
# on one core, 5-6 min in the kinetic regime, Ma 3 and eta0 <= 1e-4), and the same 24
# again at dt/2, each continuing from the end of its run at dt and stopping once
# its check is decided (at most 1.1e6 steps). The studies beyond the paper (kappa, N,
# replicas, schemes) are campaigns of their own: make studies.
campaign: paper
title: "Ellero, Espanol & Adams (2010): N = 32^2, kappa = 3, 1.1e6 steps"
quick_look: false
model:
  n_side: 32
  kappa: 3.0
  gamma: 7.0
seeds: [1]
mach: [0.1, 3.0]
eta0: [1.0e-5, 3.0e-5, 1.0e-4, 2.0e-4, 3.0e-4, 1.0e-3, 3.0e-3, 1.0e-2, 3.0e-2, 0.1, 0.3, 1.0]
relax:
  eta0: 0.1
  max_steps: 200000
shear:
  steps: 1100000        # > 1e6 after the start-up transient, as in the paper
  sample_every: 100
  stress_every: 10      # the stress summed at every 10th step, at every step where kinetic
  accel_every: 1000
  target_stderr: 0      # > 0: each run stops once every eta is this precise (a fraction of
  check_every: 0        # |eta_total|; steps the cap), tested every check_every steps (docs/protocol.md)
timestep_check:
  dt_factor: 0.5        # every point again at dt / 2 ("repeated with reduced time steps"),
  steps: null           # continuing from the end of its run at dt for up to shear.steps
  sequential: true      # steps: it stops once its check is decided (docs/findings.md),
  looks: 10             # testing itself every tenth of its steps from a fifth on; it does
  min_steps: null       # not wait for a quantity that two looks in a row give a chance
  futility: 0.1         # below futility of being decided by the cap (0: wait to the cap),
                        # nor for one the run at dt cannot carry (docs/findings.md)
replicas:               # independent relaxations of some points, whose spread checks the
  seeds: [2, 3]         # blocking errors: config/replicas.yaml (make studies)
  points: []
snapshots:
  points:
    - {mach: 3.0, eta0: 1.0e-4}
    - {mach: 3.0, eta0: 2.0e-4}
  count: 4
wave:                   # validation beyond the paper: shear-wave decay, no shear
  mach: [0.1, 3.0]
  eta0: [1.0, 0.1, 1.0e-2, 1.0e-3, 1.0e-4]
  decay_times: 1.5
  max_steps: 40000
resolution:             # beyond the paper: eta_pot against kappa = h / dx at fixed N
  kappa: []             # (config/kappa.yaml, make studies)
  mach: [0.1]
  eta0: [0.1, 1.0e-2]
size:                   # beyond the paper: the viscosities against N (config/size.yaml)
  n_side: []
analysis:               # sph analyse of each run: the PDF of a_x (Fig. 2)
  pdf_bins: 81
  pdf_span: 10.0
figures:
  pdf_mach: 3.0
  pdf_eta0: [1.0e-5, 1.0e-4, 1.0e-3, 1.0e-2]
