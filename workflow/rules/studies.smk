"""The studies beyond the main grid: the runs again at other kappa = h / dx (resolution),
other n_side (size) or other SPH schemes (kernel and viscous force), reference dt and
first seed, summarised over what they vary; the runs at the model's own value are the
main grid's."""

# One row per study: "rule", its "points" and "summary", and "over", the dimension of
# `sph study-summary --over`. The shell command is the same text in every rule, for the
# reason given in figures.smk.
STUDY_SUMMARIES = [
    {"rule": "resolution_summary", "over": "kappa", "points": RESOLUTION_POINTS,
     "summary": RESOLUTION},
    {"rule": "size_summary", "over": "n_side", "points": SIZE_POINTS, "summary": SIZE_SUMMARY},
    {"rule": "scheme_summary", "over": "scheme", "points": SCHEME_POINTS,
     "summary": SCHEME_SUMMARY},
]

for study in STUDY_SUMMARIES:

    rule:
        name:
            study["rule"]
        input:
            points=study["points"],
        output:
            summary=study["summary"],
        params:
            code=CODE["analysis"],
            config=lambda wildcards: CONFIG_JSON,
            over=study["over"],
        log:
            f"{LOGS}/{study['rule']}.log",
        benchmark:
            f"{BENCH}/{study['rule']}.tsv"
        resources:
            **job_resources(),
        shell:
            "sph study-summary {input.points} --over {params.over} --config-json {params.config:q} "
            "--out {output.summary} > {log} 2>&1"
