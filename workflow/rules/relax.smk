"""Stage 1: warm the numba cache once, then relax a perturbed lattice per (kernel, viscous
force, density, n_side, kappa, mach, seed)."""


rule warm_numba_cache:
    """Compile (and cache) every numba kernel once before the fan-out: processes that
    compile the same cached function at once can collide. The marker changes only when
    the engine does (code param), and then every run is re-made anyway. (The runs must
    not take it as ancient(): Snakemake then misses their own params changes in the
    invocation that re-makes the marker.)"""
    output:
        marker=WARMUP,
    params:
        code=CODE["engine"],
        tmp=lambda wildcards, output: os.path.dirname(output.marker),
        # each scheme the campaign runs compiles its own loops
        schemes=" ".join(",".join(s[name] for name in SCHEME) for s in RUN_SCHEMES),
    log:
        f"{LOGS}/warm_numba_cache.log",
    benchmark:
        f"{BENCH}/warm_numba_cache.tsv"
    resources:
        **job_resources(mem_mb=ENGINE_MEM_MB),
    shell:
        "(export NUMBA_NUM_THREADS={threads}; "
        "for scheme in {params.schemes}; do IFS=, read kernel force density <<< $scheme; "
        "sph relax --mach 3 --n-side 8 --kappa 2.5 --kernel $kernel --viscous-force $force "
        "--density $density "
        "--out {params.tmp}/state.nc --quiet && "
        "sph shear {params.tmp}/state.nc --eta0 0.01 --steps 20 --sample-every 10 "
        "--accel-every 10 --snapshot-every 10 --out {params.tmp}/series.nc --quiet && "
        "rm {params.tmp}/state.nc {params.tmp}/series.nc || exit 1; done && "
        "echo 'numba cache warm for code {params.code}' > {output.marker}) > {log} 2>&1"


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
        "sph relax --mach {wildcards.mach} --seed {wildcards.seed} "
        "--n-side {wildcards.n_side} --kappa {wildcards.kappa} "
        "--kernel {wildcards.kernel} --viscous-force {wildcards.viscous_force} "
        "--density {wildcards.density} "
        "--gamma {params.gamma} --relax-eta0 {params.relax[eta0]} "
        "--max-steps {params.relax[max_steps]} --out {output.state} > {log} 2>&1"
