"""The studies beyond the main grid: the runs again at other kappa = h / dx (resolution)
or other n_side (size), reference dt and first seed, summarised over what they vary; the
runs at the model's own value are the main grid's."""


rule resolution_summary:
    input:
        points=RESOLUTION_POINTS,
    output:
        summary=RESOLUTION,
    params:
        code=CODE["analysis"],
        config=lambda wildcards: CONFIG_JSON,
    log:
        f"{LOGS}/resolution_summary.log",
    benchmark:
        f"{BENCH}/resolution_summary.tsv"
    resources:
        **job_resources(),
    shell:
        "sph study-summary {input.points} --over kappa --config-json {params.config:q} "
        "--out {output.summary} > {log} 2>&1"


rule size_summary:
    input:
        points=SIZE_POINTS,
    output:
        summary=SIZE_SUMMARY,
    params:
        code=CODE["analysis"],
        config=lambda wildcards: CONFIG_JSON,
    log:
        f"{LOGS}/size_summary.log",
    benchmark:
        f"{BENCH}/size_summary.tsv"
    resources:
        **job_resources(),
    shell:
        "sph study-summary {input.points} --over n_side --config-json {params.config:q} "
        "--out {output.summary} > {log} 2>&1"
