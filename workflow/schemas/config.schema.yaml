$schema: "https://json-schema.org/draft/2020-12/schema"
description: >
  Configuration of an SPH shear-viscosity campaign (Ellero, Espanol & Adams,
  PRE 82, 046702, 2010). It says *what* to compute; how (cores, executor) is
  given on the command line or in a profile. Numbers in exponent form need a
  dot in YAML (1.0e-5, not 1e-5), or they are read as strings.
type: object
additionalProperties: false
properties:
  campaign:
    description: name of the campaign; its outputs go to results/<campaign>/ and reports/<campaign>/ (a folder name, at most 100 characters)
    type: string
    pattern: "^[A-Za-z0-9][A-Za-z0-9_.-]*$"
    maxLength: 100
    default: paper
  title:
    description: one-line label printed on every figure and in the report (no line breaks or other control characters, at most 200 characters)
    type: string
    pattern: "^[^\\x00-\\x1f\\x7f]*$"
    maxLength: 200
    default: "Ellero, Espanol & Adams (2010) campaign"
  quick_look:
    description: true for short runs; figures and captions then say they are a quick look, not the paper's statistics
    type: boolean
    default: false
  model:
    type: object
    additionalProperties: false
    default: {}
    properties:
      dimension:
        description: "2 (the paper's model) or 3: a cubic box, the flow along x, the gradient along y, z periodic (docs/3d.md); a 3D campaign takes no field snapshots and no waves"
        type: integer
        enum: [2, 3]
        default: 2
      n_side:
        description: particles per side of the initial lattice, N = n_side^D (paper 32)
        type: integer
        minimum: 4
        default: 32
      kappa:
        description: kernel support over lattice spacing, h = kappa L / n_side (paper 3)
        type: number
        exclusiveMinimum: 1
        default: 3.0
      kernel:
        description: smoothing kernel of support h (paper lucy; see sph.engine.kernel)
        type: string
        enum: &kernels [lucy, cubic, quintic, wendland-c2, quadric]
        default: lucy
      viscous_force:
        description: "dissipative pair force: espanol-revenga (the paper's Eq. 5), espanol-revenga-3d (the 3D coefficients in 2D, 25/24 eta0), morris (Morris et al. 1997), monaghan (Monaghan's artificial viscosity, alpha = 16 eta0 / (rho0 c_s h)); see sph.engine.forces"
        type: string
        enum: &viscous_forces [espanol-revenga, espanol-revenga-3d, morris, monaghan]
        default: espanol-revenga
      density:
        description: "number density: summation (the paper's Eq. 1) or continuity (integrated from the summation density of a run's first configuration, d_i += dt sum_j (w'_ij / r_ij) r_ij . v_ij); see sph.engine.forces"
        type: string
        enum: &densities [summation, continuity]
        default: summation
      gamma:
        description: exponent of the equation of state (Eq. 6; not given in the paper, 7 is usual)
        type: number
        minimum: 1
        default: 7.0
  seeds:
    description: seeds of the initial perturbation; each seed is an independent replica of every point
    type: array
    items: {type: integer, minimum: 0, maximum: 4294967295}
    minItems: 1
    uniqueItems: true
    default: [1]
  mach:
    description: Mach numbers Ma = shear_rate L / c_s (paper 0.1 and 3)
    type: array
    items: {type: number, exclusiveMinimum: 0}
    minItems: 1
    uniqueItems: true
    default: [0.1, 3.0]
  eta0:
    description: input viscosities eta0 [mass/(length time)], each > 0 (paper 1e-5 to 1)
    type: array
    items: {type: number, exclusiveMinimum: 0}
    minItems: 1
    uniqueItems: true
    default: [1.0e-5, 3.0e-5, 1.0e-4, 2.0e-4, 3.0e-4, 1.0e-3, 3.0e-3, 1.0e-2, 3.0e-2, 0.1, 0.3, 1.0]
  relax:
    description: the unsheared prerun that turns the perturbed lattice into a calm disordered state
    type: object
    additionalProperties: false
    default: {}
    properties:
      eta0:
        description: viscosity of the relaxation
        type: number
        exclusiveMinimum: 0
        default: 0.1
      max_steps:
        description: step cap; the prerun fails if not relaxed by then
        type: integer
        minimum: 1
        default: 200000
  shear:
    description: the sheared production runs (dt is the engine's default, the paper's where it applies)
    type: object
    additionalProperties: false
    default: {}
    properties:
      steps:
        description: time steps of each production run, transient included (paper > 1e6 after the transient)
        type: integer
        minimum: 1
        default: 1100000
      sample_every:
        description: steps per record of the stress series (each record is the mean over its window)
        type: integer
        minimum: 1
        default: 100
      stress_every:
        description: the stress (every observable of a record) is summed at every this many steps (a divisor of sample_every), and at every step while the flow is kinetic (the pairs built at every step), where a step's stress is nearly independent of the last; 1 sums every step. At 10 a step with a Verlet list costs 13-19% less, and the standard errors of the viscosities grow by at most 0.5% at the default grid's points that are not kinetic (docs/protocol.md)
        type: integer
        minimum: 1
        default: 10
      accel_every:
        description: steps between samples of a_x of all particles (multiple of sample_every)
        type: integer
        minimum: 1
        default: 1000
      target_stderr:
        description: run each shear run to this precision (sph shear-to-precision) - it stops once the standard error of every eta (kin, pot, diss, total; blocking with a plateau) is at most this fraction of |eta_total| and its kept window is stationary, steps (and timestep_check.steps) being the cap; 0 runs every step, the paper's fixed length
        type: number
        minimum: 0
        exclusiveMaximum: 1
        default: 0
      check_every:
        description: steps between the tests of target_stderr (a multiple of sample_every); 0 tests every tenth of the run's steps
        type: integer
        minimum: 0
        default: 0
  timestep_check:
    description: every point is run again at dt times dt_factor, continuing from the end of its run at dt (the two windows follow each other in time; from the relaxed state if that run failed); each quantity (the viscosities, <rho>, the kurtoses) is judged by an equivalence test within its own margin (3% of a viscosity's own size with a floor in eta0, sph.analysis.verdict.MARGINS)
    type: object
    additionalProperties: false
    default: {}
    properties:
      dt_factor:
        type: number
        exclusiveMinimum: 0
        exclusiveMaximum: 1
        default: 0.5
      steps:
        description: steps of the run at dt times dt_factor (a multiple of shear.sample_every); null gives shear.steps, half the physical time of the run at dt at dt_factor 0.5; with sequential, the cap
        type: [integer, "null"]
        minimum: 1
        default: null
      sequential:
        description: the repeat stops once every checked quantity that the findings read is decided against the run at dt, equivalent or different, or cannot be decided by the cap (sph shear-to-equivalence, a sequential equivalence test with the z of its looks); false runs every step
        type: boolean
        default: true
      looks:
        description: at most this many tests of a sequential repeat, every steps / looks steps; each at the z (Bonferroni) that keeps a false "equivalent" at any of them at 2.3%
        type: integer
        minimum: 1
        default: 10
      min_steps:
        description: no test of a sequential repeat before this many steps (its own transient and blocking plateau); null gives a fifth of its steps
        type: [integer, "null"]
        minimum: 0
        default: null
      futility:
        description: a sequential repeat stops waiting for a quantity whose chance of being decided by the cap, averaged over what its true difference may be given the repeat so far (the predictive power), is below this at two looks in a row; 0 waits to the cap. It never waits for a quantity that the run at dt cannot carry (it drifts there, has no blocking plateau there, or is a viscosity whose energy balance is not shown there)
        type: number
        minimum: 0
        exclusiveMaximum: 1
        default: 0.1
  replicas:
    description: independent replicas (other seeds, each its own relaxation) of some points at the reference dt; the summary compares their spread with the blocking errors of the runs (the seeds of the main grid count too); an empty list runs none
    type: object
    additionalProperties: false
    default: {}
    properties:
      seeds:
        description: further seeds of the replicas
        type: array
        items: {type: integer, minimum: 0, maximum: 4294967295}
        uniqueItems: true
        default: []
      points:
        type: array
        items:
          type: object
          additionalProperties: false
          required: [mach, eta0]
          properties:
            mach: {type: number, exclusiveMinimum: 0}
            eta0: {type: number, exclusiveMinimum: 0}
        default: []
  snapshots:
    description: field snapshots (Fig. 4) are recorded in the reference-dt runs of these points
    type: object
    additionalProperties: false
    default: {}
    properties:
      points:
        type: array
        items:
          type: object
          additionalProperties: false
          required: [mach, eta0]
          properties:
            mach: {type: number, exclusiveMinimum: 0}
            eta0: {type: number, exclusiveMinimum: 0}
        default: [{mach: 3.0, eta0: 1.0e-4}, {mach: 3.0, eta0: 2.0e-4}]
      count:
        description: snapshots per run, evenly spaced; the figure shows the last
        type: integer
        minimum: 1
        default: 4
  wave:
    description: shear-wave decay in a periodic box (no shear), an independent measure of the viscosity a flow feels; an empty eta0 list runs none
    type: object
    additionalProperties: false
    default: {}
    properties:
      mach:
        description: Mach numbers of the wave runs (each in the grid's mach)
        type: array
        items: {type: number, exclusiveMinimum: 0}
        default: [0.1]
      eta0:
        description: input viscosities of the wave runs
        type: array
        items: {type: number, exclusiveMinimum: 0}
        default: [1.0, 0.1, 1.0e-2, 1.0e-3]
      decay_times:
        description: run length in decay times rho0 / (eta0 k^2) of the input viscosity
        type: number
        exclusiveMinimum: 0
        default: 1.5
      max_steps:
        description: step cap of a wave run (small eta0 decays slowly); at least two amplitude records of 10 steps
        type: integer
        minimum: 20
        default: 40000
  resolution:
    description: resolution study, the potential viscosity against kappa = h / dx at fixed N (the paper - eta_pot tends to zero as kappa grows); runs at the reference dt and the first seed, shear.steps each; an empty kappa list runs none
    type: object
    additionalProperties: false
    default: {}
    properties:
      kappa:
        description: kernel supports over lattice spacing (model.kappa's runs are the main grid's)
        type: array
        items: {type: number, exclusiveMinimum: 1}
        default: []
      mach:
        description: Mach numbers of the study
        type: array
        items: {type: number, exclusiveMinimum: 0}
        default: [0.1]
      eta0:
        description: input viscosities of the study
        type: array
        items: {type: number, exclusiveMinimum: 0}
        default: [0.1]
  size:
    description: size study, the viscosities against the number of particles N = n_side^2 at fixed kappa (the paper - eta_kin depends only weakly on N); runs at the reference dt and the first seed, shear.steps each; their cost grows as N; an empty n_side list runs none
    type: object
    additionalProperties: false
    default: {}
    properties:
      n_side:
        description: particles per side (model.n_side's runs are the main grid's)
        type: array
        items: {type: integer, minimum: 4}
        uniqueItems: true
        default: []
      mach:
        description: Mach numbers of the study
        type: array
        items: {type: number, exclusiveMinimum: 0}
        default: [3.0]
      eta0:
        description: input viscosities of the study
        type: array
        items: {type: number, exclusiveMinimum: 0}
        default: [1.0e-4]
  schemes:
    description: scheme study beyond the paper, the implicit viscosities of other SPH schemes (kernel, viscous force and density) at model's n_side and kappa; runs at the reference dt and the first seed, shear.steps each, from each scheme's own prerun; an empty models list runs none
    type: object
    additionalProperties: false
    default: {}
    properties:
      models:
        description: the schemes beside model's own (whose runs are the main grid's), each a kernel, a viscous force and a density (summation unless given)
        type: array
        items:
          type: object
          additionalProperties: false
          required: [kernel, viscous_force]
          properties:
            kernel:
              description: smoothing kernel (as model.kernel)
              type: string
              enum: *kernels
            viscous_force:
              description: dissipative pair force (as model.viscous_force)
              type: string
              enum: *viscous_forces
            density:
              description: number density (as model.density)
              type: string
              enum: *densities
              default: summation
        default: []
      mach:
        description: Mach numbers of the study (each needs its prerun, so a scheme's runs start from its own relaxation)
        type: array
        items: {type: number, exclusiveMinimum: 0}
        default: [0.1]
      eta0:
        description: input viscosities of the study
        type: array
        items: {type: number, exclusiveMinimum: 0}
        default: [0.1]
  analysis:
    description: options of sph analyse (rule analyse, one job per run) - the PDF of a_x / sigma after the transient cut, pooled over the seeds in the summary and drawn in Fig. 2
    type: object
    additionalProperties: false
    default: {}
    properties:
      pdf_bins:
        description: number of bins of the PDF of a_x / sigma
        type: integer
        minimum: 5
        maximum: 10000
        default: 81
      pdf_span:
        description: the PDF covers -span..span standard deviations
        type: number
        minimum: 1
        default: 10.0
  figures:
    description: what the figures show (the PDF's bins and range are analysis.pdf_bins and analysis.pdf_span)
    type: object
    additionalProperties: false
    default: {}
    properties:
      pdf_mach:
        description: Mach number of the acceleration PDFs of Fig. 2 (paper 3)
        type: number
        exclusiveMinimum: 0
        default: 3.0
      pdf_eta0:
        description: eta0 values of the PDFs of Fig. 2 (each in the eta0 grid); the fit is made to the smallest
        type: array
        items: {type: number, exclusiveMinimum: 0}
        minItems: 1
        default: [1.0e-5, 1.0e-4, 1.0e-3, 1.0e-2]
