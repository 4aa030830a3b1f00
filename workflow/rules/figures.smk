"""Stage 4: the figures (PNG and PDF) in reports/<campaign>/, one rule per row of FIGURES:
the paper's Figs. 1-4 from the summary and the snapshot runs, the validation figures, and
the scheme study's."""

# "--title=..." keeps a title that starts with "-" an argument; a function keeps Snakemake
# from reading braces in it as wildcards
FIGURE_STYLE = (f"--title={shlex.quote(config['title'])}"
                f"{' --quick-look' if config['quick_look'] else ''}")

# One row per figure. "command": the subcommand of `sph figures`; "stem": the outputs
# reports/<campaign>/<stem>.png and .pdf; "caption": workflow/report/<caption>.rst, also
# the name of the log and the benchmark under figures/; "category", "label": where the
# report shows it; "inputs": each passed as --<name> <path(s)>, in this order; "options"
# (optional): further options of the subcommand, --<name> <value>; "drawn" (optional,
# default true): whether `all` asks for it; "resources" (optional): what differs from
# DEFAULT_RESOURCES.
FIGURES = [
    {"rule": "figure_viscosity", "command": "fig1", "stem": "fig1_viscosity",
     "caption": "fig1", "category": "Figures", "label": "Fig. 1",
     "inputs": {"summary": SUMMARY}},
    {"rule": "figure_accel_pdf", "command": "fig2", "stem": "fig2_accel_pdf",
     "caption": "fig2", "category": "Figures", "label": "Fig. 2",
     "inputs": {"summary": SUMMARY},
     "options": {"pdf-mach": config["figures"]["pdf_mach"],
                 "pdf-eta0": " ".join(fmt(config["figures"]["pdf_eta0"]))}},
    {"rule": "figure_kurtosis", "command": "fig3", "stem": "fig3_kurtosis",
     "caption": "fig3", "category": "Figures", "label": "Fig. 3",
     "inputs": {"summary": SUMMARY}},
    {"rule": "figure_snapshots", "command": "fig4", "stem": "fig4_snapshots",
     "caption": "fig4", "category": "Figures", "label": "Fig. 4",
     "inputs": {"series": SNAPSHOT_SERIES}, "drawn": bool(SNAPSHOT_POINTS),
     "resources": {"mem_mb": 2000 + IN_JOB_SNAKEMAKE_MB}},
    {"rule": "figure_profile", "command": "profile", "stem": "fig_profile",
     "caption": "fig_profile", "category": "Validation", "label": "velocity profile",
     "inputs": {"summary": SUMMARY}},
    {"rule": "figure_rdf", "command": "rdf", "stem": "fig_rdf",
     "caption": "fig_rdf", "category": "Validation", "label": "g(r)",
     "inputs": {"summary": SUMMARY}},
    {"rule": "figure_wave", "command": "wave", "stem": "fig_wave",
     "caption": "fig_wave", "category": "Validation", "label": "shear wave",
     "inputs": {"waves": WAVE_SUMMARY, "summary": SUMMARY}, "drawn": bool(ALL_WAVES)},
    {"rule": "figure_kappa", "command": "kappa", "stem": "fig_kappa",
     "caption": "fig_kappa", "category": "Validation", "label": "resolution",
     "inputs": {"resolution": RESOLUTION}, "drawn": bool(STUDY["kappa"])},
    {"rule": "figure_size", "command": "size", "stem": "fig_size",
     "caption": "fig_size", "category": "Validation", "label": "size",
     "inputs": {"sizes": SIZE_SUMMARY}, "drawn": bool(SIZES["n_side"])},
    {"rule": "figure_schemes", "command": "schemes", "stem": "fig_schemes",
     "caption": "fig_schemes", "category": "Beyond the paper", "label": "SPH schemes",
     "inputs": {"schemes": SCHEME_SUMMARY}, "drawn": bool(SCHEMES["models"])},
]
ALL_FIGURES = [f"{REPORTS}/{fig['stem']}.{ext}" for fig in FIGURES if fig.get("drawn", True)
               for ext in ("png", "pdf")]

# The shell command is the same text in every rule, and what differs between the figures
# is in the params: Snakemake evaluates the shell expression again when a job runs, by
# which time a loop variable holds its last value (snakemake/snakemake#2832, 9.27.1 too).
for fig in FIGURES:

    rule:
        name:
            fig["rule"]
        input:
            **fig["inputs"],
        output:
            png=report(f"{REPORTS}/{fig['stem']}.png", caption=f"../report/{fig['caption']}.rst",
                       category=fig["category"], labels={"figure": fig["label"]}),
            pdf=f"{REPORTS}/{fig['stem']}.pdf",
        params:
            code=CODE["figures"],
            style=lambda wildcards: FIGURE_STYLE,
            command=fig["command"],
            # the inputs and options as `sph figures` takes them
            args=" ".join(
                [f"--{key} {' '.join(value) if isinstance(value, list) else value}"
                 for key, value in {**fig["inputs"], **fig.get("options", {})}.items()]),
        log:
            f"{LOGS}/figures/{fig['caption']}.log",
        benchmark:
            f"{BENCH}/figures/{fig['caption']}.tsv"
        resources:
            **job_resources(**fig.get("resources", {})),
        shell:
            "sph figures {params.command} {params.args} --out {output.png} {output.pdf} "
            "{params.style} > {log} 2>&1"
