"""Stage 3b: every point at dt against dt * dt_factor, continued from the end of the run at
dt, an equivalence test (sph.campaign.timestep_check); failing points are flagged, never
dropped."""


rule timestep_check:
    input:
        points=ALL_POINTS,
    output:
        check=TIMESTEP,
        table=report(TIMESTEP_TABLE, caption="../report/timestep_check.rst",
                     category="Time-step check"),
    params:
        code=CODE["analysis"],
        check=config["timestep_check"],
        # the z of the repeat's own looks: the final verdict is its last look
        looks=config["timestep_check"]["looks"] if config["timestep_check"]["sequential"] else 1,
    log:
        f"{LOGS}/timestep_check.log",
    benchmark:
        f"{BENCH}/timestep_check.tsv"
    resources:
        **job_resources(),
    shell:
        "sph timestep-check {input.points} --dt-factor {params.check[dt_factor]} "
        "--looks {params.looks} --out {output.check} --csv {output.table} > {log} 2>&1"
