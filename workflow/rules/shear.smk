"""Stage 2: sheared production runs, one per (kernel, viscous force, n_side, kappa, mach,
eta0, dt factor, seed)."""


rule shear:
    """Lees-Edwards production run from a relaxed state; dt is the engine's default
    (the paper's where it applies) times the dt factor, and the run covers the same
    physical time at every dt factor (shear.steps / dt factor steps)."""
    input:
        warm=WARMUP,
        state=STATE,
    output:
        series=SERIES,
    params:
        code=CODE["run"],
        shear=config["shear"],
        snapshot_every=snapshot_every,
        steps=lambda wildcards: steps_at(config, wildcards.factor),
    log:
        f"{LOGS}/shear/{RUN}.log",
    benchmark:
        f"{BENCH}/shear/{RUN}.tsv"
    priority: lambda wildcards: priority_of(shear_cost(wildcards))
    resources:
        **job_resources(
            mem_mb=shear_mem_mb,
            runtime=lambda wildcards: run_minutes(steps_at(config, wildcards.factor),
                                                  wildcards.n_side, wildcards.kappa),
        ),
    shell:
        "export NUMBA_NUM_THREADS={threads}; "
        "sph shear {input.state} --eta0 {wildcards.eta0} --dt-factor {wildcards.factor} "
        "--steps {params.steps} --sample-every {params.shear[sample_every]} "
        "--accel-every {params.shear[accel_every]} --snapshot-every {params.snapshot_every} "
        "--on-failure record "
        "--out {output.series} > {log} 2>&1"
