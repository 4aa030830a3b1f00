"""Stage 1: warm the numba cache once, then relax a perturbed lattice per (kernel, viscous
force, density, n_side, kappa, mach, seed)."""


# A tiny relax and shear of every scheme the campaign runs (each compiles its own loops),
# then the command of the rule's stage ({params.then}); the marker names the code it warmed.
WARM_SHELL = (
    "(export NUMBA_NUM_THREADS={threads}; mkdir -p {params.tmp} && "
    "for scheme in {params.schemes}; do IFS=, read kernel force density <<< $scheme; "
    f"sph relax --dim {DIMENSION} --mach 3 --n-side 8 --kappa 2.5 --kernel $kernel "
    "--viscous-force $force --density $density --out {params.tmp}/state.nc --quiet && "
    "sph shear {params.tmp}/state.nc --eta0 0.01 --steps 20 --sample-every 10 "
    f"--accel-every 10 --snapshot-every {10 if DIMENSION == 2 else 0} "
    "--out {params.tmp}/series.nc --quiet && "
    "{params.then}rm {params.tmp}/state.nc {params.tmp}/series.nc || exit 1; done && "
    "echo 'numba cache warm for code {params.code}' > {output.marker}) > {log} 2>&1")
# each scheme the campaign runs compiles its own loops
WARM_SCHEMES = " ".join(",".join(s[name] for name in SCHEME) for s in RUN_SCHEMES)


rule warm_numba_cache:
    """Compile (and cache) every numba kernel of the engine once before the fan-out:
    processes that compile the same cached function at once can collide. The marker
    changes only when the engine does (code param), and then every run is re-made anyway.
    (The runs must not take it as ancient(): Snakemake then misses their own params
    changes in the invocation that re-makes the marker.)"""
    output:
        marker=WARMUP,
    params:
        code=CODE["engine"],
        tmp=f"{RESULTS}/warmup/engine",
        schemes=WARM_SCHEMES,
        then="",
    log:
        f"{LOGS}/warm_numba_cache.log",
    benchmark:
        f"{BENCH}/warm_numba_cache.tsv"
    resources:
        **job_resources(mem_mb=ENGINE_MEM_MB),
    shell:
        WARM_SHELL


rule warm_analysis_cache:
    """The same for the compiled code of the analysis (the snapshots' vorticity), which
    every analyse job would otherwise compile at once; made again when the analysis
    changes, when its jobs run again anyway."""
    input:
        warm=WARMUP,
    output:
        marker=WARM_ANALYSIS,
    params:
        code=CODE["analysis"],
        tmp=f"{RESULTS}/warmup/analysis",
        schemes=WARM_SCHEMES,
        then=f"sph analyse {RESULTS}/warmup/analysis/series.nc "
        f"--out {RESULTS}/warmup/analysis/point.nc && rm {RESULTS}/warmup/analysis/point.nc && ",
    log:
        f"{LOGS}/warm_analysis_cache.log",
    benchmark:
        f"{BENCH}/warm_analysis_cache.tsv"
    resources:
        **job_resources(mem_mb=ENGINE_MEM_MB),
    shell:
        WARM_SHELL


rule relax:
    """Unsheared prerun: perturbed lattice -> calm, disordered state (criteria recorded
    in the state file, see sph.run.relax)."""
    input:
        warm=WARMUP,
    output:
        state=STATE,
    params:
        code=CODE["run"],
        gamma=config["model"]["gamma"],  # the scheme is in the wildcards
        relax=config["relax"],
    log:
        f"{LOGS}/relax/{PRERUN}.log",
    benchmark:
        f"{BENCH}/relax/{PRERUN}.tsv"
    priority: relax_priority
    resources:
        **job_resources(
            mem_mb=ENGINE_MEM_MB,
            runtime=lambda wildcards: run_minutes(config["relax"]["max_steps"], wildcards.n_side,
                                                  wildcards.kappa, margin=1.5),
        ),
    shell:
        "export NUMBA_NUM_THREADS={threads}; "
        f"sph relax --dim {DIMENSION} --mach {{wildcards.mach}} --seed {{wildcards.seed}} "
        "--n-side {wildcards.n_side} --kappa {wildcards.kappa} "
        "--kernel {wildcards.kernel} --viscous-force {wildcards.viscous_force} "
        "--density {wildcards.density} "
        "--gamma {params.gamma} --relax-eta0 {params.relax[eta0]} "
        "--max-steps {params.relax[max_steps]} --out {output.state} > {log} 2>&1"
