"""Stage 2: sheared production runs, one per (kernel, viscous force, n_side, kappa, mach,
eta0, dt factor, seed)."""


# A run to a target precision, and a sequential repeat of the time-step check, are commands
# of their own, whose code fingerprints hold the analysis that decides where they stop (a
# run of fixed length does not depend on it). The runs at dt and their repeats are two
# rules, so that each has constant params (Snakemake does not track a params function's
# value for re-runs, snakemake/snakemake#3895).
TO_PRECISION = config["shear"]["target_stderr"] > 0
SEQUENTIAL = config["timestep_check"]["sequential"]
PRECISION = (f"shear-to-precision --target-stderr {config['shear']['target_stderr']} "
             f"--check-every {config['shear']['check_every']}")
# the command of every run, from its rule's params
SHEAR_SHELL = (
    "export NUMBA_NUM_THREADS={threads}; "
    "sph {params.command} {input.state} --eta0 {wildcards.eta0} --dt-factor {wildcards.factor} "
    "--steps {params.steps} --sample-every {params.shear[sample_every]} "
    "--stress-every {params.shear[stress_every]} "
    "--accel-every {params.shear[accel_every]} --snapshot-every {params.snapshot_every} "
    "{params.start}--on-failure record "
    "--out {output.series} > {log} 2>&1")


def shear_runtime(wildcards):
    return run_minutes(steps_at(config, wildcards.factor), wildcards.n_side, wildcards.kappa)


rule shear:
    """Lees-Edwards production run at dt from a relaxed state; dt is the engine's default
    (the paper's where it applies). With shear.target_stderr it stops once its viscosities
    are that precise (its steps the cap); the series records why a run stopped."""
    wildcard_constraints:
        factor="1",
    input:
        warm=WARMUP,
        state=STATE,
    output:
        series=SERIES,
    params:
        code=CODE["precision" if TO_PRECISION else "run"],
        command=PRECISION if TO_PRECISION else "shear",
        shear=config["shear"],
        snapshot_every=snapshot_every,
        steps=config["shear"]["steps"],
        start="",
    log:
        f"{LOGS}/shear/{RUN}.log",
    benchmark:
        f"{BENCH}/shear/{RUN}.tsv"
    priority: shear_priority
    resources:
        **job_resources(mem_mb=shear_mem_mb, runtime=shear_runtime),
    shell:
        SHEAR_SHELL


rule repeat:
    """The time-step check's run at dt times dt_factor: it continues from the end of the
    run at dt, over timestep_check.steps steps (from the relaxed state if that run failed),
    and with timestep_check.sequential stops once its check against that run's point is
    decided (sph shear-to-equivalence, sph.campaign.sequential; its steps the cap). The
    repeat is made again whenever that point is, or the code that decides where it stops
    changes (its fingerprint): an edit of the analysis re-runs the repeats, not the runs at
    dt."""
    wildcard_constraints:
        factor=r"0\.[0-9]+|[0-9](?:\.[0-9]+)?e-[0-9]+",  # below 1, as format_value writes it
    input:
        warm=WARMUP,
        state=STATE,
        reference=reference_series,
        reference_point=lambda wildcards: reference_series(wildcards, POINT) if SEQUENTIAL else [],
    output:
        series=SERIES,
    params:
        code=CODE["equivalence" if SEQUENTIAL else "precision" if TO_PRECISION else "run"],
        check=config["timestep_check"],
        command=lambda wildcards, input: (
            f"shear-to-equivalence --reference {input.reference_point} --looks "
            f"{config['timestep_check']['looks']} --futility "
            f"{config['timestep_check']['futility']}"
            + ("" if config["timestep_check"]["min_steps"] is None else
               f" --min-steps {config['timestep_check']['min_steps']}")
            if SEQUENTIAL else PRECISION if TO_PRECISION else "shear"),
        shear=config["shear"],
        snapshot_every=0,
        steps=steps_at(config, config["timestep_check"]["dt_factor"]),
        start=lambda wildcards, input: f"--continue-from {input.reference} ",
    log:
        f"{LOGS}/shear/{RUN}.log",
    benchmark:
        f"{BENCH}/shear/{RUN}.tsv"
    priority: shear_priority
    resources:
        **job_resources(mem_mb=shear_mem_mb, runtime=shear_runtime),
    shell:
        SHEAR_SHELL
