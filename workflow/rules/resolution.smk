"""Resolution study: the runs again at other kappa = h / dx (reference dt, first seed),
summarised over kappa; the runs at model.kappa are the main grid's own."""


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
        "sph resolution-summary {input.points} --config-json {params.config:q} "
        "--out {output.summary} > {log} 2>&1"
