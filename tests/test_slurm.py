"""The smoke campaign on a real single-node SLURM cluster, through profiles/slurm.

Marker ``slurm`` (runs by default; deselect with ``pytest -m "not slurm"``). The fixture
starts munged, slurmctld and slurmd (Debian packages ``munge`` and ``slurm-wlm``) as
child processes of the test, without systemd, each with its own key, socket, ports,
slurm.conf and state in a temporary directory, so that nothing of the machine's own
configuration is read or changed. It runs config/smoke.yaml with
``snakemake --profile profiles/slurm`` (snakemake-executor-plugin-slurm), overriding only
what a user edits (partition, account) and what this test cluster needs (no accounting
database, so job states come from squeue), then checks the outputs with the local smoke
run's own checks (tests/test_workflow.py), that every job went through SLURM, and that
the jobs found the numba cache the ``warm_numba_cache`` job compiled. Afterwards it
cancels the cluster's jobs and stops exactly the daemons it started (by their PIDs).
A second test runs the 3D campaign at smoke size (config/smoke-3d.yaml) the same way, as
a 3D campaign is meant to run. A third sends one shear run through sbatch with a 1-minute
limit and checks that, stopped by the limit, it resumes from its checkpoint when
submitted again.

Needs root (slurmd starts each job as its user) and the two packages; without them the
test is skipped, except under CI (CI=true), where it fails: `.ci/run` installs them.
22 minutes on 2 cores of an AMD EPYC (znver3) beside a run on one of them: the 2D smoke
campaign 11.4 minutes, the 3D one 7.7, the resubmitted run 2.6.
"""

import importlib.util
import os
import re
import shutil
import socket
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
import yaml

# the local smoke run's checks of the outputs
from tests.test_workflow import (REPO, check_figures_and_report, check_runs_and_points,
                                 check_summary, workflow_copy)

pytestmark = pytest.mark.slurm

IN_CI = os.environ.get("CI", "").lower() == "true"
DAEMONS = ("munged", "slurmctld", "slurmd")
CLIENTS = ("sbatch", "srun", "squeue", "scontrol", "scancel", "sinfo")
PARTITION = "sphtest"
# seconds: the smoke campaign (36 jobs, each with about 10-20 s of Snakemake start-up in
# the job) took 6 to 10 minutes through SLURM on a 2-core machine running other work
WORKFLOW_TIMEOUT = 1500


def unavailable(reason: str):
    """Skip, or fail under CI, where the SLURM test must run."""
    if IN_CI:
        pytest.fail(f"CI=true but {reason}", pytrace=False)
    pytest.skip(reason)


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def wait_for(what: str, ready, procs: dict, timeout: float = 30.0):
    """Poll ``ready()`` until it is true; fail early if a daemon died."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        for name, proc in procs.items():
            if proc.poll() is not None:
                raise RuntimeError(f"{name} exited with {proc.returncode} while waiting "
                                   f"for {what}")
        if ready():
            return
        time.sleep(0.5)
    raise RuntimeError(f"timed out waiting for {what}")


SLURM_CONF = """\
# A one-node test cluster: written by tests/test_slurm.py, used only by its daemons.
ClusterName=sphtest
SlurmctldHost={host}(127.0.0.1)
SlurmctldPort={ctld_port}
SlurmdPort={slurmd_port}
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket={munge_socket}
StateSaveLocation={root}/state
SlurmdSpoolDir={root}/spool
SlurmctldPidFile={root}/slurmctld.pid
SlurmdPidFile={root}/slurmd.pid
SlurmctldLogFile={root}/log/slurmctld.log
SlurmdLogFile={root}/log/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
# no cgroups in a container: track processes by parent, no task binding
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core_Memory
DefMemPerCPU=1000
# no slurmdbd: sacct cannot answer, so the plugin is told to ask squeue, which sees a
# finished job for MinJobAge seconds (the plugin wants >= 3 x its first status delay;
# an hour keeps every job of the run in scontrol for the checks)
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MinJobAge=3600
SchedulerType=sched/backfill
MpiDefault=none
MailProg=/bin/true
ReturnToService=2
{node} NodeAddr=127.0.0.1 State=UNKNOWN
PartitionName={partition} Nodes={host} Default=YES MaxTime=INFINITE State=UP
"""


@pytest.fixture(scope="module")
def slurm_cluster(tmp_path_factory):
    """A running one-node SLURM cluster; yields the environment its clients need."""
    if os.geteuid() != 0:
        unavailable("the SLURM test starts slurmd and needs root")
    path = os.pathsep.join([os.environ.get("PATH", os.defpath), "/usr/sbin", "/sbin"])
    missing = [name for name in (*DAEMONS, *CLIENTS, "munge")
               if shutil.which(name, path=path) is None]
    if missing:
        unavailable(f"SLURM/munge not found ({', '.join(missing)}): "
                    "apt-get install slurm-wlm munge")
    if importlib.util.find_spec("snakemake_executor_plugin_slurm") is None:
        unavailable("snakemake-executor-plugin-slurm is not installed: pip install -e '.[slurm]'")

    root = tmp_path_factory.mktemp("slurm")
    for sub in ("munge", "state", "spool", "log"):
        (root / sub).mkdir(mode=0o700)
    key = root / "munge" / "munge.key"
    with open(os.open(key, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600), "wb") as f:
        f.write(os.urandom(1024))
    munge_socket = root / "munge" / "munge.socket"

    node = subprocess.run(["slurmd", "-C"], capture_output=True, text=True, check=True)
    node_line = node.stdout.splitlines()[0]  # NodeName=... CPUs=... RealMemory=...
    host = re.match(r"NodeName=(\S+)", node_line).group(1)
    conf = root / "slurm.conf"
    conf.write_text(SLURM_CONF.format(
        host=host, root=root, munge_socket=munge_socket, node=node_line,
        partition=PARTITION, ctld_port=free_port(), slurmd_port=free_port()))
    env = {**os.environ, "SLURM_CONF": str(conf), "PATH": path}  # the daemons are in sbin
    # Inside a job the plugin starts the rule with `srun`, from an environment without
    # SLURM_* variables, SLURM_CONF too. A real cluster's srun finds slurm.conf in its
    # default place (or configless from slurmd); this one's is in the temporary directory,
    # so an srun first on the PATH (which jobs inherit) points at it.
    (root / "bin").mkdir()
    srun = root / "bin" / "srun"
    real_srun = shutil.which("srun", path=path)
    srun.write_text(f'#!/bin/sh\nSLURM_CONF={conf} exec {real_srun} "$@"\n')
    srun.chmod(0o755)
    env["PATH"] = f"{root / 'bin'}{os.pathsep}{env['PATH']}"

    procs: dict[str, subprocess.Popen] = {}

    def start(name, *args):
        log = open(root / "log" / f"{name}.out", "wb")
        procs[name] = subprocess.Popen([name, *args], env=env, stdin=subprocess.DEVNULL,
                                       stdout=log, stderr=subprocess.STDOUT,
                                       start_new_session=True)
        log.close()

    def client(*args, timeout=20):
        return subprocess.run(args, env=env, capture_output=True, text=True, timeout=timeout)

    try:
        # -F: stay in the foreground (the PID is the daemon's); --force: run as root
        start("munged", "-F", "--force", f"--socket={munge_socket}", f"--key-file={key}",
              f"--pid-file={root}/munge/munged.pid", f"--log-file={root}/log/munged.log",
              f"--seed-file={root}/munge/munged.seed")
        wait_for("munged", lambda: munge_socket.exists(), procs)
        start("slurmctld", "-D", "-c", "-f", str(conf))
        wait_for("slurmctld", lambda: "UP" in client("scontrol", "ping").stdout, procs)
        start("slurmd", "-D", "-f", str(conf))
        wait_for("an idle node", lambda: client("sinfo", "-h", "-o", "%T").stdout.strip()
                 in ("idle", "mixed", "allocated"), procs, timeout=60)
        yield {"env": env, "root": root, "conf": conf}
    except RuntimeError as err:
        logs = "\n".join(f"--- {p.name}\n{p.read_text(errors='replace')[-2000:]}"
                         for p in sorted((root / "log").iterdir()))
        pytest.fail(f"test cluster did not start: {err}\n{logs}", pytrace=False)
    finally:
        if "slurmctld" in procs and procs["slurmctld"].poll() is None:
            # jobs left by a failed run: cancel them through our own controller
            ids = client("squeue", "-h", "-o", "%i").stdout.split()
            if ids:
                client("scancel", *ids)
                deadline = time.monotonic() + 30
                while client("squeue", "-h", "-t", "R,CG", "-o", "%i").stdout.strip() \
                        and time.monotonic() < deadline:
                    time.sleep(1)
        for name in reversed(list(procs)):  # slurmd, slurmctld, munged
            proc = procs[name]
            if proc.poll() is None:
                proc.terminate()
                try:
                    proc.wait(timeout=30)
                except subprocess.TimeoutExpired:
                    proc.kill()
                    proc.wait(timeout=10)


def profile_overrides() -> list[str]:
    """profiles/slurm's default resources with the test cluster's partition and account."""
    profile = yaml.safe_load((REPO / "profiles/slurm/config.yaml").read_text())
    resources = {**profile["default-resources"], "slurm_partition": PARTITION,
                 "slurm_account": "sphtest"}
    return ["--default-resources", *(f"{k}={v}" for k, v in resources.items())]


def campaign_through_slurm(slurm_cluster, where: Path, configfile: str) -> dict:
    """The campaign of ``configfile`` run through profiles/slurm on the test cluster in the
    workflow copy ``where``: its directory, log and numba cache."""
    # A cold numba cache of its own (the engine puts it under $XDG_CACHE_HOME, which
    # sbatch --export=ALL passes on), so the warm_numba_cache job really compiles.
    cache = where / "xdg-cache"
    env = {**slurm_cluster["env"], "XDG_CACHE_HOME": str(cache)}
    env.pop("NUMBA_CACHE_DIR", None)
    command = [
        "timeout", "-k", "30", str(WORKFLOW_TIMEOUT),
        sys.executable, "-m", "snakemake", "--snakefile", str(where / "Snakefile"),
        "--directory", str(where), "--profile", str(REPO / "profiles/slurm"),
        "--configfile", configfile, *profile_overrides(),
        # no accounting on the test cluster: job states from squeue (needs MinJobAge)
        "--slurm-status-command", "squeue",
        # first status check after 2 s, not 40 s: the smoke jobs take seconds
        "--slurm-init-seconds-before-status-checks", "2",
        "--slurm-keep-successful-logs",
    ]
    started = time.monotonic()
    run = subprocess.run(command, env=env, cwd=where, capture_output=True, text=True,
                         stdin=subprocess.DEVNULL)
    (where / "snakemake.log").write_text(run.stdout + run.stderr)
    elapsed = time.monotonic() - started
    if run.returncode:
        ctld = (slurm_cluster["root"] / "log/slurmctld.log").read_text(errors="replace")
        pytest.fail(f"snakemake through SLURM exited {run.returncode} after {elapsed:.0f} s"
                    f"{' (timeout)' if run.returncode in (124, 137) else ''}\n"
                    f"{run.stderr[-6000:]}\n--- slurmctld.log\n{ctld[-3000:]}", pytrace=False)
    print(f"{configfile} through SLURM: {elapsed:.0f} s")
    return {"where": where, "log": run.stdout + run.stderr, "cache": cache, **slurm_cluster}


@pytest.fixture(scope="module")
def slurm_smoke(slurm_cluster, tmp_path_factory):
    """The smoke campaign run through profiles/slurm on the test cluster."""
    return campaign_through_slurm(slurm_cluster, workflow_copy(tmp_path_factory.mktemp(
        "slurm_smoke")), "config/smoke.yaml")


def test_slurm_runs_the_3d_campaign_at_smoke_size(slurm_cluster, tmp_path):
    """config/smoke-3d.yaml (N = 8^3, 2 eta0 x 2 Mach, 2000 steps) through profiles/slurm,
    as a 3D campaign runs on a cluster: the summary over the grid with finite viscosities,
    3D runs (dimension 3, z and vz in their final states), Fig. 1 and the findings page,
    and every shear run an sbatch job."""
    done = campaign_through_slurm(slurm_cluster, workflow_copy(tmp_path), "config/smoke-3d.yaml")
    results = tmp_path / "results/smoke-3d"
    with xr.open_dataset(results / "summary.nc") as s:
        np.testing.assert_allclose(s["mach"], [0.1, 3.0])
        np.testing.assert_allclose(s["eta0"], [1e-4, 1e-2])
        assert s.attrs["dimension"] == 3
        for name in ("eta_kin", "eta_pot", "eta_diss", "eta_total"):
            assert np.all(np.isfinite(s[name])), name
    series = sorted((results / "shear").rglob("*.nc"))
    assert len(series) == 2 * 2 * 2
    with xr.open_dataset(series[0]) as ds:
        assert ds.attrs["dimension"] == 3 and ds["final_z"].size == 512
    reports = tmp_path / "reports/smoke-3d"
    assert (reports / "fig1_viscosity.png").read_bytes()[:4] == b"\x89PNG"
    assert "eta_diss = eta0" in (reports / "findings.html").read_text()
    shear_logs = list((tmp_path / ".snakemake/slurm_logs/rule_shear").rglob("*.log"))
    assert len(shear_logs) == 2 * 2, done["log"][-3000:]  # the dt/2 repeats: rule repeat


def test_slurm_smoke_outputs_follow_the_contract(slurm_smoke):
    """The same outputs as the local smoke run: summary contract, runs, points, figures."""
    where = slurm_smoke["where"]
    check_summary(where)
    check_runs_and_points(where)
    check_figures_and_report(where)


def test_slurm_every_job_went_through_slurm(slurm_smoke):
    """Every job of the DAG was an sbatch job of this cluster that completed there, with
    the rule's threads, memory and time limit; its log is under .snakemake/slurm_logs."""
    log = slurm_smoke["log"]
    submitted = dict(re.findall(r"Job (\d+) has been submitted with SLURM jobid (\d+)", log))
    finished = re.search(r"(\d+) of (\d+) steps \(100%\) done", log)
    assert finished, log[-3000:]
    # every step but the target rule "all" (which runs no command) was a SLURM job
    assert len(submitted) == int(finished.group(2)) - 1 >= 25, (len(submitted), finished)
    ctld = (slurm_smoke["root"] / "log/slurmctld.log").read_text(errors="replace")
    done = set(re.findall(r"_job_complete: JobId=(\d+) done", ctld))
    assert set(submitted.values()) <= done, set(submitted.values()) - done
    logs = {p.stem for p in (slurm_smoke["where"] / ".snakemake/slurm_logs").rglob("*.log")}
    assert set(submitted.values()) <= logs
    # the requests the rules declare reached SLURM (one shear job, via scontrol)
    shear = next((slurm_smoke["where"] / ".snakemake/slurm_logs/rule_shear").rglob("*.log"))
    job = subprocess.run(["scontrol", "show", "job", shear.stem], env=slurm_smoke["env"],
                         capture_output=True, text=True, timeout=20).stdout
    assert "JobState=COMPLETED" in job and f"Partition={PARTITION}" in job, job
    assert re.search(r"NumCPUs=1\b", job) and re.search(r"TimeLimit=00:0[0-9]:00", job), job
    mem = re.search(r"mem=(\d+)M", job)
    assert mem and int(mem.group(1)) >= 1000, job  # the engine (600) + IN_JOB_SNAKEMAKE_MB


def test_slurm_jobs_found_the_warm_numba_cache(slurm_smoke):
    """The warm_numba_cache job compiled the engine's kernels into the (shared) cache, and
    warm_analysis_cache the analysis's, and no job after them had to compile again: every
    cache file is older than the marker of the warm-up of its stage."""
    dirs = list((slurm_smoke["cache"] / "sph-viscosity").glob("numba-*"))
    assert len(dirs) == 1, dirs
    files = [p for p in dirs[0].rglob("*") if p.suffix in (".nbi", ".nbc")]
    assert len(files) >= 10, files
    warmup = slurm_smoke["where"] / "results/smoke/warmup"
    markers = {"engine": warmup / "numba_cache.txt", "analysis": warmup / "analysis_cache.txt"}
    stage = {p: next(s for s in markers if p.relative_to(dirs[0]).parts[0].startswith(s))
             for p in files}
    assert set(stage.values()) == set(markers), stage
    late = [p for p in files if p.stat().st_mtime > markers[stage[p]].stat().st_mtime]
    assert not late, f"written after the warm-up, by a later job: {late}"


def _sbatch(cluster, where: Path, minutes: int, command: str) -> str:
    """Submit ``command`` as a batch job with a time limit; its job id."""
    out = subprocess.run(["sbatch", "--parsable", f"--partition={PARTITION}", f"--time={minutes}",
                          "--ntasks=1", "--mem=1000", f"--chdir={where}", "--output=job-%j.log",
                          "--wrap", command], env=cluster["env"], capture_output=True, text=True,
                         timeout=30, check=True)
    return out.stdout.strip().split(";")[0]


def _finished_state(cluster, job: str, timeout: float) -> str:
    """JobState of ``job`` once it has left the queue (the test cluster keeps it in
    scontrol for MinJobAge)."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        shown = subprocess.run(["scontrol", "show", "job", job], env=cluster["env"],
                               capture_output=True, text=True, timeout=20).stdout
        state = re.search(r"JobState=(\w+)", shown)
        if state and state.group(1) not in ("PENDING", "RUNNING", "CONFIGURING", "COMPLETING"):
            return state.group(1)
        time.sleep(2)
    raise AssertionError(f"job {job} still queued after {timeout:.0f} s")


def test_a_run_killed_at_its_time_limit_resumes_when_resubmitted(slurm_cluster, tmp_path):
    """The path of a campaign job that outlives its runtime: SLURM stops the shear run at
    its 1-minute limit (SIGTERM, then SIGKILL after KillWait = 30 s); the run checkpoints
    on SIGTERM and exits 143, leaving no output. The same command submitted again, as
    Snakemake's retry does, resumes from the checkpoint and completes the run. The run is
    sized from a measured speed to need about 150 s, so that the first job must be
    stopped (SLURM enforces the limit within about 30 s) and the second has work left."""
    from sph import read_dataset
    from sph.cli import main

    state = tmp_path / "state.nc"
    assert main(["relax", "--mach", "3", "--n-side", "16", "--out", str(state), "--quiet"]) == 0
    started = time.monotonic()
    assert main(["shear", str(state), "--eta0", "1e-2", "--steps", "20000", "--sample-every",
                 "100", "--accel-every", "10000", "--no-checkpoint", "--quiet",
                 "--out", str(tmp_path / "timing.nc")]) == 0
    rate = 20000 / (time.monotonic() - started)
    steps = int(150 * rate) // 10000 * 10000
    out = tmp_path / "series.nc"
    command = (f"{sys.executable} -m sph shear {state} --eta0 1e-2 --steps {steps} "
               f"--sample-every 100 --accel-every 10000 --checkpoint-minutes 0.25 --quiet "
               f"--out {out}")
    first = _sbatch(slurm_cluster, tmp_path, 1, command)
    assert _finished_state(slurm_cluster, first, timeout=240) == "TIMEOUT"
    log = (tmp_path / f"job-{first}.log").read_text()
    assert not out.exists() and (tmp_path / "series.nc.checkpoint").exists(), log
    second = _sbatch(slurm_cluster, tmp_path, 5, command)
    assert _finished_state(slurm_cluster, second, timeout=400) == "COMPLETED", \
        (tmp_path / f"job-{second}.log").read_text()
    attrs = read_dataset(out).attrs
    assert attrs["resumed"] == 1 and attrs["steps"] == steps and attrs["status"] == "complete"
    assert not (tmp_path / "series.nc.checkpoint").exists()

