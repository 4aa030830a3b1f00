"""Stage 3: per-run analysis into small point files, then the campaign summary."""


rule analyse:
    """Transient cut (sph.analysis.statistics.equilibration_cut on the total P_xy), viscosities with
    blocking errors, <rho>, kurtosis and PDF of a_x after the cut."""
    input:
        warm=WARM_ANALYSIS,
        series=SERIES,
    output:
        point=POINT,
    params:
        code=CODE["analysis"],
        bins=config["analysis"]["pdf_bins"],
        span=config["analysis"]["pdf_span"],
    log:
        f"{LOGS}/analyse/{RUN}.log",
    benchmark:
        f"{BENCH}/analyse/{RUN}.tsv"
    resources:
        **job_resources(mem_mb=shear_mem_mb),
    shell:
        "sph analyse {input.series} --bins {params.bins} --span {params.span} "
        "--out {output.point} > {log} 2>&1"


rule summarize:
    """All points (sph.campaign.summary.open_points) and the time-step verdicts -> summary
    (mach, eta0), with the spread of the replicas against the runs' blocking errors."""
    input:
        points=ALL_POINTS,
        check=TIMESTEP,
        replicas=REPLICA_POINTS,
    output:
        summary=SUMMARY,
    params:
        code=CODE["analysis"],
        config=lambda wildcards: CONFIG_JSON,
        replicas=lambda wildcards, input: (f"--replicas {' '.join(input.replicas)}"
                                           if input.replicas else ""),
    log:
        f"{LOGS}/summarize.log",
    benchmark:
        f"{BENCH}/summarize.tsv"
    resources:
        **job_resources(mem_mb=2000 + IN_JOB_SNAKEMAKE_MB),
    shell:
        "sph summarize {input.points} --timestep {input.check} --config-json {params.config:q} "
        "{params.replicas} --out {output.summary} > {log} 2>&1"
