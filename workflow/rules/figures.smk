"""Stage 4: the paper's Figs. 1-4 (PNG and PDF) from the summary and the snapshot runs."""


rule figure_viscosity:
    input:
        summary=SUMMARY,
    output:
        png=report(f"{REPORTS}/fig1_viscosity.png", caption="../report/fig1.rst",
                   category="Figures", labels={"figure": "Fig. 1"}),
        pdf=f"{REPORTS}/fig1_viscosity.pdf",
    params:
        code=CODE["figures"],
        style=FIGURE_STYLE,
    log:
        f"{LOGS}/figures/fig1.log",
    benchmark:
        f"{BENCH}/figures/fig1.tsv"
    resources:
        **job_resources(),
    shell:
        "sph figures fig1 --summary {input.summary} --out {output.png} {output.pdf} "
        "{params.style} > {log} 2>&1"


rule figure_accel_pdf:
    input:
        summary=SUMMARY,
    output:
        png=report(f"{REPORTS}/fig2_accel_pdf.png", caption="../report/fig2.rst",
                   category="Figures", labels={"figure": "Fig. 2"}),
        pdf=f"{REPORTS}/fig2_accel_pdf.pdf",
    params:
        code=CODE["figures"],
        style=FIGURE_STYLE,
        mach=config["figures"]["pdf_mach"],
        eta0=" ".join(fmt(config["figures"]["pdf_eta0"])),
    log:
        f"{LOGS}/figures/fig2.log",
    benchmark:
        f"{BENCH}/figures/fig2.tsv"
    resources:
        **job_resources(),
    shell:
        "sph figures fig2 --summary {input.summary} --pdf-mach {params.mach} "
        "--pdf-eta0 {params.eta0} --out {output.png} {output.pdf} {params.style} > {log} 2>&1"


rule figure_kurtosis:
    input:
        summary=SUMMARY,
    output:
        png=report(f"{REPORTS}/fig3_kurtosis.png", caption="../report/fig3.rst",
                   category="Figures", labels={"figure": "Fig. 3"}),
        pdf=f"{REPORTS}/fig3_kurtosis.pdf",
    params:
        code=CODE["figures"],
        style=FIGURE_STYLE,
    log:
        f"{LOGS}/figures/fig3.log",
    benchmark:
        f"{BENCH}/figures/fig3.tsv"
    resources:
        **job_resources(),
    shell:
        "sph figures fig3 --summary {input.summary} --out {output.png} {output.pdf} "
        "{params.style} > {log} 2>&1"


rule figure_snapshots:
    input:
        series=SNAPSHOT_SERIES,
    output:
        png=report(f"{REPORTS}/fig4_snapshots.png", caption="../report/fig4.rst",
                   category="Figures", labels={"figure": "Fig. 4"}),
        pdf=f"{REPORTS}/fig4_snapshots.pdf",
    params:
        code=CODE["figures"],
        style=FIGURE_STYLE,
    log:
        f"{LOGS}/figures/fig4.log",
    benchmark:
        f"{BENCH}/figures/fig4.tsv"
    resources:
        **job_resources(mem_mb=2000 + IN_JOB_SNAKEMAKE_MB),
    shell:
        "sph figures fig4 --series {input.series} --out {output.png} {output.pdf} "
        "{params.style} > {log} 2>&1"


rule figure_profile:
    input:
        summary=SUMMARY,
    output:
        png=report(f"{REPORTS}/fig_profile.png", caption="../report/fig_profile.rst",
                   category="Validation", labels={"figure": "velocity profile"}),
        pdf=f"{REPORTS}/fig_profile.pdf",
    params:
        code=CODE["figures"],
        style=FIGURE_STYLE,
    log:
        f"{LOGS}/figures/fig_profile.log",
    benchmark:
        f"{BENCH}/figures/fig_profile.tsv"
    resources:
        **job_resources(),
    shell:
        "sph figures profile --summary {input.summary} --out {output.png} {output.pdf} "
        "{params.style} > {log} 2>&1"
