"""Stage 2: sheared production runs, one per (kernel, viscous force, n_side, kappa, mach,
eta0, dt factor, seed)."""


# a run to a target precision, and a sequential repeat of the time-step check, are commands
# of their own, whose code fingerprints hold the analysis that decides where they stop (a
# run of fixed length does not depend on it)
TO_PRECISION = config["shear"]["target_stderr"] > 0
SEQUENTIAL = config["timestep_check"]["sequential"]


def shear_command(wildcards, input):
    """The command of a run: a repeat at a smaller dt tests itself against the point of the
    run at dt (sequential), a run to a precision against its target, or runs every step."""
    if input.reference_point:
        check = config["timestep_check"]
        first = check["min_steps"]
        return (f"shear-to-equivalence --reference {input.reference_point} --looks "
                f"{check['looks']}" + ("" if first is None else f" --min-steps {first}"))
    if TO_PRECISION:
        return (f"shear-to-precision --target-stderr {config['shear']['target_stderr']} "
                f"--check-every {config['shear']['check_every']}")
    return "shear"


def shear_code(wildcards):
    """The fingerprint of the command a run uses (shear_command)."""
    if SEQUENTIAL and float(wildcards.factor) != 1.0:
        return CODE["equivalence"]
    return CODE["precision" if TO_PRECISION else "run"]


def reference_point(wildcards):
    """The point of the run at dt that a sequential repeat tests itself against."""
    if not SEQUENTIAL or float(wildcards.factor) == 1.0:
        return []
    return POINT.format(**{**dict(wildcards.items()), "factor": format_value(1.0)})


rule shear:
    """Lees-Edwards production run from a relaxed state; dt is the engine's default
    (the paper's where it applies) times the dt factor. The run at a dt factor other than
    1 (the time-step check's) continues from the end of the run at dt, over
    timestep_check.steps steps (from the relaxed state if that run failed), and with
    timestep_check.sequential stops once its check against that run's point is decided
    (sph.campaign.sequential; its steps the cap). With shear.target_stderr, each run at dt
    stops once its viscosities are that precise (its steps the cap); the series records
    why a run stopped."""
    input:
        warm=WARMUP,
        state=STATE,
        reference=reference_series,
        reference_point=reference_point,
    output:
        series=SERIES,
    params:
        code=shear_code,
        command=shear_command,
        shear=config["shear"],
        snapshot_every=snapshot_every,
        steps=lambda wildcards: steps_at(config, wildcards.factor),
        start=lambda wildcards, input: f"--continue-from {input.reference} " if input.reference else "",
    log:
        f"{LOGS}/shear/{RUN}.log",
    benchmark:
        f"{BENCH}/shear/{RUN}.tsv"
    priority: shear_priority
    resources:
        **job_resources(
            mem_mb=shear_mem_mb,
            runtime=lambda wildcards: run_minutes(steps_at(config, wildcards.factor),
                                                  wildcards.n_side, wildcards.kappa),
        ),
    shell:
        "export NUMBA_NUM_THREADS={threads}; "
        "sph {params.command} {input.state} --eta0 {wildcards.eta0} --dt-factor {wildcards.factor} "
        "--steps {params.steps} --sample-every {params.shear[sample_every]} "
        "--accel-every {params.shear[accel_every]} --snapshot-every {params.snapshot_every} "
        "{params.start}--on-failure record "
        "--out {output.series} > {log} 2>&1"
