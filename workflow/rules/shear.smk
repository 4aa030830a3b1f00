"""Stage 2: sheared production runs, one per (kernel, viscous force, n_side, kappa, mach,
eta0, dt factor, seed)."""


# a run to a target precision is its own command, whose code fingerprint holds the analysis
# that decides where it stops (a run of fixed length does not depend on it)
TO_PRECISION = config["shear"]["target_stderr"] > 0


rule shear:
    """Lees-Edwards production run from a relaxed state; dt is the engine's default
    (the paper's where it applies) times the dt factor. The run at a dt factor other than
    1 (the time-step check's) continues from the end of the run at dt, over
    timestep_check.steps steps (from the relaxed state if that run failed). With
    shear.target_stderr, each run stops once its viscosities are that precise (its steps
    the cap); the series records why it stopped."""
    input:
        warm=WARMUP,
        state=STATE,
        reference=reference_series,
    output:
        series=SERIES,
    params:
        code=CODE["precision" if TO_PRECISION else "run"],
        command=(f"shear-to-precision --target-stderr {config['shear']['target_stderr']} "
                 f"--check-every {config['shear']['check_every']}" if TO_PRECISION else "shear"),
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
