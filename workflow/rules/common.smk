"""Helpers of the campaign workflow: paths, grid, resources. No rules here."""

import json
import math
import os
import shlex
import sys

import yaml

from sph.campaign.config import steps_at
from sph.data.contract import format_value, scheme_name
from sph.data.fingerprint import stage_fingerprint
from sph.engine.forces import DENSITIES, VISCOUS_FORCES
from sph.engine.kernel import KERNELS

CAMPAIGN = config["campaign"]
# the resolved config for the provenance of the summaries; given to params through a
# function, so that Snakemake does not read braces in it (a title's) as wildcards
CONFIG_JSON = json.dumps(config, sort_keys=True)
RESULTS = f"results/{CAMPAIGN}"
REPORTS = f"reports/{CAMPAIGN}"
LOGS = f"{RESULTS}/logs"
BENCH = f"{RESULTS}/benchmarks"

N_SIDE = str(config["model"]["n_side"])
# 2 (the paper's) or 3: one campaign runs in one dimension (config/3d.yaml)
DIMENSION = config["model"]["dimension"]
KAPPA = format_value(config["model"]["kappa"])
# the model's scheme; every run's path starts with its kernel, viscous force and density
SCHEME = {name: config["model"][name] for name in ("kernel", "viscous_force", "density")}
DT_FACTORS = [1.0, config["timestep_check"]["dt_factor"]]
# Code fingerprints per stage: an edit to the engine re-runs the simulations, an edit to
# the analysis re-runs the analysis, an edit to the figure code only redraws.
CODE = {stage: stage_fingerprint(stage)
        for stage in ("engine", "run", "precision", "equivalence", "analysis", "figures")}
# Jobs find the `sph` of the Python environment that runs Snakemake, whatever the PATH.
shell.prefix(f"set -euo pipefail; export PATH={shlex.quote(os.path.dirname(sys.executable))}:$PATH; ")
# Engine speed on one core [particle-steps/s] from which the runs' time limits are
# estimated (run_minutes), with a margin, so that a slow node, two runs sharing a machine
# or the kinetic regime (a list rebuild at nearly every step) stay inside the limit. The
# cost grows with the number of neighbours, as kappa^2. Measured speeds:
# docs/performance.md.
PARTICLE_STEPS_PER_SECOND = 2.5e6
# Memory of the Snakemake processes in a cluster job, on top of the rule's command: under
# SLURM (profiles/slurm) the job runs Snakemake, which starts the rule through srun in a
# second one; each holds about 150 MB of its own (230 MB RSS, measured) besides shared
# libraries. Every rule's mem_mb includes this, so that a memory limit (cgroups) fits.
IN_JOB_SNAKEMAKE_MB = 400
# The resources of every job, mem_mb [MB] (IN_JOB_SNAKEMAKE_MB included) and runtime
# [min], where its rule does not say otherwise through job_resources. No rule declares
# threads: each runs one single-threaded process, Snakemake's default of 1 thread, which
# NUMBA_NUM_THREADS follows.
DEFAULT_RESOURCES = {"mem_mb": 1000 + IN_JOB_SNAKEMAKE_MB, "runtime": 10}
# Memory [MB] of a job that runs the engine: the interpreter and numba, and Snakemake.
ENGINE_MEM_MB = 600 + IN_JOB_SNAKEMAKE_MB


wildcard_constraints:
    kernel="|".join(KERNELS),
    viscous_force="|".join(VISCOUS_FORCES),
    density="|".join(DENSITIES),
    n_side=r"[0-9]+",
    kappa=r"[0-9.e+-]+",
    mach=r"[0-9.e+-]+",
    eta0=r"[0-9.e+-]+",
    factor=r"[0-9.e+-]+",
    seed=r"[0-9]+",


def fmt(values):
    """Canonical wildcard text of each grid value (1e-05, 0.0003, 3)."""
    return [format_value(v) for v in values]


MACHS, ETA0S, SEEDS, FACTORS = (fmt(config["mach"]), fmt(config["eta0"]),
                                [str(s) for s in config["seeds"]], fmt(DT_FACTORS))
SNAPSHOT_POINTS = [(format_value(p["mach"]), format_value(p["eta0"]))
                   for p in config["snapshots"]["points"]]

WARMUP = f"{RESULTS}/warmup/numba_cache.txt"
WARM_ANALYSIS = f"{RESULTS}/warmup/analysis_cache.txt"
PRERUN = "{kernel}/{viscous_force}/{density}/n{n_side}/kappa{kappa}/ma{mach}_seed{seed}"
STATE = f"{RESULTS}/relax/{PRERUN}.nc"
RUN = "{kernel}/{viscous_force}/{density}/n{n_side}/kappa{kappa}/ma{mach}/eta{eta0}/dt{factor}_seed{seed}"
SERIES = f"{RESULTS}/shear/{RUN}.nc"
POINT = f"{RESULTS}/points/{RUN}.nc"
ALL_POINTS = expand(POINT, **SCHEME, n_side=N_SIDE, kappa=KAPPA, mach=MACHS, eta0=ETA0S, factor=FACTORS, seed=SEEDS)
# the runs at dt that a time-step check's run continues from
CONTINUED = set(expand(SERIES, **SCHEME, n_side=N_SIDE, kappa=KAPPA, mach=MACHS, eta0=ETA0S,
                       factor=format_value(1.0), seed=SEEDS))
TIMESTEP = f"{RESULTS}/timestep_check.nc"
TIMESTEP_TABLE = f"{RESULTS}/timestep_check.csv"
SUMMARY = f"{RESULTS}/summary.nc"
SNAPSHOT_SERIES = [SERIES.format(**SCHEME, n_side=N_SIDE, kappa=KAPPA, mach=m, eta0=e, factor=format_value(1.0),
                                 seed=SEEDS[0]) for m, e in SNAPSHOT_POINTS]

WAVE_MACHS, WAVE_ETA0S = fmt(config["wave"]["mach"]), fmt(config["wave"]["eta0"])
WAVE = f"{RESULTS}/wave/ma{{mach}}/eta{{eta0}}.nc"
WAVE_SUMMARY = f"{RESULTS}/wave_summary.nc"
FINDINGS = f"{REPORTS}/findings.html"
COST = f"{RESULTS}/cost.csv"
ALL_WAVES = expand(WAVE, mach=WAVE_MACHS, eta0=WAVE_ETA0S)

# the studies beyond the main grid: runs again at other kappa, or at other n_side (reference
# dt, first seed); the runs at the model's own value are the main grid's
STUDY = config["resolution"]
RESOLUTION_POINTS = expand(POINT, **SCHEME, n_side=N_SIDE, kappa=fmt(STUDY["kappa"]),
                           mach=fmt(STUDY["mach"]), eta0=fmt(STUDY["eta0"]),
                           factor=format_value(1.0), seed=SEEDS[0])
RESOLUTION = f"{RESULTS}/resolution_summary.nc"
REPLICA_POINTS = [POINT.format(**SCHEME, n_side=N_SIDE, kappa=KAPPA, mach=format_value(p["mach"]),
                               eta0=format_value(p["eta0"]), factor=format_value(1.0), seed=s)
                  for p in config["replicas"]["points"]
                  for s in config["replicas"]["seeds"] if str(s) not in SEEDS]
SIZES = config["size"]
SIZE_POINTS = expand(POINT, **SCHEME, n_side=[str(n) for n in SIZES["n_side"]], kappa=KAPPA,
                     mach=fmt(SIZES["mach"]), eta0=fmt(SIZES["eta0"]),
                     factor=format_value(1.0), seed=SEEDS[0])
SIZE_SUMMARY = f"{RESULTS}/size_summary.nc"
SCHEMES = config["schemes"]
# the model's own scheme first, then the study's others, each once
SCHEME_LIST = list({scheme_name(**s): s for s in [SCHEME, *SCHEMES["models"]]}.values())
SCHEME_POINTS = [POINT.format(**s, n_side=N_SIDE, kappa=KAPPA, mach=m, eta0=e,
                              factor=format_value(1.0), seed=SEEDS[0])
                 for s in SCHEME_LIST for m in fmt(SCHEMES["mach"]) for e in fmt(SCHEMES["eta0"])]
SCHEME_SUMMARY = f"{RESULTS}/scheme_summary.nc"
RUN_SCHEMES = SCHEME_LIST if SCHEMES["models"] else [SCHEME]


def study_result(own, values, campaign, name):
    """The summary of a study for the findings: this campaign's (``own``) if it runs the
    study (``values``), else that of the study's own campaign (make studies, whose model
    is the default's) if it has been run and this campaign's model is the default's too,
    else none (its rows then say how to run it)."""
    if values:
        return [own]
    with open(os.path.join(workflow.basedir, "config/config.yaml")) as default:
        model = yaml.safe_load(default)["model"]
    same = all(config["model"][key] == value for key, value in model.items()) and (
        DIMENSION == 2) and (
        tuple(SCHEME.values()) == (next(iter(KERNELS)), next(iter(VISCOUS_FORCES)),
                                   next(iter(DENSITIES))))
    other = f"results/{campaign}/{name}"
    return [other] if same and campaign != CAMPAIGN and os.path.exists(other) else []


def snapshot_every(wildcards):
    """Steps between snapshots: count per run, on the sample grid; 0 where none are wanted."""
    if ((wildcards.mach, wildcards.eta0) not in SNAPSHOT_POINTS or wildcards.kappa != KAPPA
            or tuple(wildcards[name] for name in SCHEME) != tuple(SCHEME.values())
            or wildcards.n_side != N_SIDE or float(wildcards.factor) != 1.0):
        return 0
    shear = config["shear"]
    every = shear["steps"] // config["snapshots"]["count"]
    return max(shear["sample_every"], every // shear["sample_every"] * shear["sample_every"])


#: the cost of a 3D particle-step over a 2D one with as many neighbours (AMD EPYC, znver4:
#: 2.7 ms a step at N = 16^3, kappa = 2, about 30 neighbours; 0.9-1.1 ms at N = 64^2,
#: kappa = 3, 28)
COST_3D = 2.5


def run_cost(steps, n_side, kappa):
    """Cost [particle-steps] of a run of ``steps`` at n_side^D particles: the pairs per
    particle grow as the ball of radius kappa, pi kappa^2 (4/3 pi kappa^3 in 3D; measured
    at kappa = 3 in 2D, and no cheaper below)."""
    ball = math.pi * float(kappa) ** 2 if DIMENSION == 2 else 4 / 3 * math.pi * float(kappa) ** 3
    per_pair = 1.0 if DIMENSION == 2 else COST_3D
    return int(steps) * int(n_side) ** DIMENSION * max(1.0, ball / (9 * math.pi)) * per_pair


def run_minutes(steps, n_side, kappa, margin=8.0):
    """Runtime estimate [min] of a run of ``steps`` at n_side^2 particles and ``kappa``,
    with a margin and start-up."""
    return math.ceil(margin * run_cost(steps, n_side, kappa) / PARTICLE_STEPS_PER_SECOND / 60) + 2


def priority_of(cost):
    """Scheduling priority of a job of ``cost`` [particle-steps], in units of 1e5: the
    scheduler starts the costliest ready job first, so that the campaign does not end
    with one long run on one core while the other idles (longest processing time first)."""
    return math.ceil(cost / 1e5)


def shear_cost(wildcards):
    """Cost [particle-steps] of the shear run ``wildcards`` name."""
    return run_cost(steps_at(config, wildcards.factor), wildcards.n_side, wildcards.kappa)


def reference_series(wildcards, path=SERIES):
    """The series a time-step check's run (dt factor other than 1) continues from: the run
    at dt of the same point (its ``path``: the series, or its point); none for a run at
    dt."""
    if float(wildcards.factor) == 1.0:
        return []
    return path.format(**{**dict(wildcards.items()), "factor": format_value(1.0)})


def shear_priority(wildcards):
    """A run at dt goes before the time-step check's run that continues from it: its cost
    plus that run's, its critical path (longest processing time first)."""
    cost = shear_cost(wildcards)
    if float(wildcards.factor) == 1.0 and SERIES.format(**dict(wildcards.items())) in CONTINUED:
        cost += run_cost(steps_at(config, DT_FACTORS[1]), wildcards.n_side, wildcards.kappa)
    return priority_of(cost)


def relax_priority(wildcards):
    """A relaxation goes before the runs it gates: its own cost plus that of the longest
    chain of shear runs it starts (a run at dt and the one continuing from it), its
    critical path."""
    longest = sum(steps_at(config, factor) for factor in FACTORS)
    return priority_of(run_cost(config["relax"]["max_steps"], wildcards.n_side, wildcards.kappa)
                       + run_cost(longest, wildcards.n_side, wildcards.kappa))


def shear_mem_mb(wildcards):
    """Memory [MB]: interpreter and numba, plus the a_x and c_x samples and snapshots."""
    shear = config["shear"]
    n_particles = int(wildcards.n_side) ** DIMENSION
    samples = steps_at(config, wildcards.factor) // shear["accel_every"] * n_particles * 16 * 3
    every = snapshot_every(wildcards)
    snaps = (shear["steps"] // every if every else 0) * n_particles * 7 * 8 * 3
    return ENGINE_MEM_MB + math.ceil((samples + snaps) / 1e6)


def job_resources(**overrides):
    """DEFAULT_RESOURCES with ``overrides`` (values, or functions of the wildcards), for
    the resources directive of every rule: each states its own, so that the fallbacks of
    a profile (default-resources in profiles/slurm) never apply."""
    unknown = set(overrides) - set(DEFAULT_RESOURCES)
    if unknown:
        raise ValueError(f"job_resources: unknown resource {', '.join(sorted(unknown))}")
    return {**DEFAULT_RESOURCES, **overrides}
