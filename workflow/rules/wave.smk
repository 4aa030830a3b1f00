"""Validation: shear-wave decay in a periodic box, and the paper's findings checked."""


rule wave:
    """A transverse wave v_x = A sin(2 pi y / L) on the relaxed state of the first seed,
    left to decay without shear; the decay rate measures the viscosity the flow feels."""
    input:
        warm=WARMUP,
        state=STATE.format(**SCHEME, n_side=N_SIDE, kappa=KAPPA, mach="{mach}", seed=SEEDS[0]),
    output:
        wave=WAVE,
    params:
        code=CODE["run"],
        wave=config["wave"],
    log:
        f"{LOGS}/wave/ma{{mach}}/eta{{eta0}}.log",
    benchmark:
        f"{BENCH}/wave/ma{{mach}}/eta{{eta0}}.tsv"
    priority: priority_of(run_cost(config["wave"]["max_steps"], N_SIDE, KAPPA))
    resources:
        **job_resources(
            mem_mb=ENGINE_MEM_MB,
            runtime=run_minutes(config["wave"]["max_steps"], N_SIDE, KAPPA),  # max_steps bounds it
        ),
    shell:
        "export NUMBA_NUM_THREADS={threads}; "
        "sph wave {input.state} --eta0 {wildcards.eta0} --decay-times {params.wave[decay_times]} "
        "--max-steps {params.wave[max_steps]} --out {output.wave} --quiet > {log} 2>&1"


rule wave_summary:
    """Decay fits (sph.analysis.statistics.fit_decay) of every wave run: eta_eff over (mach, eta0)."""
    input:
        waves=ALL_WAVES,
    output:
        summary=WAVE_SUMMARY,
    params:
        code=CODE["analysis"],
    log:
        f"{LOGS}/wave_summary.log",
    benchmark:
        f"{BENCH}/wave_summary.tsv"
    resources:
        **job_resources(),
    shell:
        "sph wave-summary {input.waves} --out {output.summary} > {log} 2>&1"


rule cost:
    """What the campaign cost (sph.campaign.cost): core-seconds by stage and kind of run,
    the wall time its jobs spanned, the cores busy and the CPU, from the benchmark files
    of every job before it (the figures, the time-step table and the summaries)."""
    input:
        summary=SUMMARY,
        timestep=TIMESTEP_TABLE,
        figures=ALL_FIGURES,
    output:
        table=report(COST, caption="../report/cost.rst", category="Cost"),
    params:
        code=CODE["analysis"],
        benchmarks=BENCH,
    log:
        f"{LOGS}/cost.log",
    resources:
        **job_resources(),
    shell:
        "sph cost {params.benchmarks} --out {output.table} > {log} 2>&1"


rule findings:
    """The paper's stated findings (Sec. IV), each with our value and a verdict,
    computed from the summary (sph.analysis.findings), with the studies' claims from this
    campaign's studies or else from their own campaigns' (make studies), where they exist."""
    input:
        summary=SUMMARY,
        cost=COST,  # after every other job, whose cost goes into the footer
        resolution=study_result(RESOLUTION, STUDY["kappa"], "kappa", "resolution_summary.nc"),
        sizes=study_result(SIZE_SUMMARY, SIZES["n_side"], "size", "size_summary.nc"),
    output:
        html=report(FINDINGS, caption="../report/findings.rst", category="Validation",
                    labels={"figure": "findings"}),
    params:
        code=CODE["analysis"],
        title=lambda wildcards: shlex.quote(f"--title={config['title']}"),
        benchmarks=BENCH,
        studies=lambda wildcards, input: " ".join(
            f"--{name} {paths[0]}" for name, paths in (("resolution", input.resolution),
                                                       ("sizes", input.sizes)) if paths),
    log:
        f"{LOGS}/findings.log",
    benchmark:
        f"{BENCH}/findings.tsv"
    resources:
        **job_resources(),
    shell:
        "sph findings {input.summary} {params.title} --benchmarks {params.benchmarks} "
        "--out {output.html} {params.studies} > {log} 2>&1"
