"""The Snakemake campaign workflow, end to end on config/smoke.yaml, and its config checks.

Every test here runs Snakemake in a subprocess (marker ``workflow``; ``make check`` leaves
them out). The end-to-end tests copy the Snakefile, config/ and workflow/ into a
temporary directory and run ``snakemake --cores 2 --configfile config/smoke.yaml``
there (1-3 minutes, numba compile included), then checks that every output exists,
opens, and follows the data contract. The config's refusals are checked in-process in
tests/test_config.py; here, that the Snakefile runs them before any job.
"""

import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from sph.campaign.timestep_check import CHECKED
from sph.data.provenance import sha256_file

pytest.importorskip("snakemake")

REPO = Path(__file__).resolve().parents[1]
SNAKEMAKE = [sys.executable, "-m", "snakemake"]


def workflow_copy(where: Path) -> Path:
    for name in ("Snakefile", "config", "workflow"):
        source = REPO / name
        if source.is_dir():
            shutil.copytree(source, where / name)
        else:
            shutil.copy(source, where / name)
    return where


def snakemake(where: Path, *args, timeout=900, env=None) -> subprocess.CompletedProcess:
    return subprocess.run([*SNAKEMAKE, "--snakefile", str(where / "Snakefile"),
                           "--directory", str(where), *args],
                          capture_output=True, text=True, timeout=timeout, cwd=where, env=env)


@pytest.fixture(scope="module")
def smoke(tmp_path_factory) -> Path:
    where = workflow_copy(tmp_path_factory.mktemp("smoke"))
    run = snakemake(where, "--cores", "2", "--configfile", "config/smoke.yaml")
    assert run.returncode == 0, run.stdout[-3000:] + run.stderr[-5000:]
    return where


def check_summary(where: Path) -> None:
    """summary.nc: dims (mach, eta0) over the config's grid, every viscosity with its
    standard error, density, kurtosis, transient cut, time-step verdict, per-run provenance."""
    with xr.open_dataset(where / "results/smoke/summary.nc") as s:
        assert s.attrs["sph_kind"] == "summary"
        np.testing.assert_allclose(s["mach"], [0.1, 3.0])
        np.testing.assert_allclose(s["eta0"], [1e-4, 1e-2])
        for name in ("eta_kin", "eta_pot", "eta_diss", "eta_total", "eta_energy"):
            assert s[name].dims == ("mach", "eta0"), name
            assert s[f"{name}_stderr"].dims == ("mach", "eta0"), name
            assert np.all(np.isfinite(s[name])), name
            assert np.all(s[f"{name}_stderr"] >= 0), name
        for name in ("rho_mean", "accel_kurtosis", "velocity_kurtosis", "timestep_ok",
                     "transient_cut_time", "profile_shear_ratio", "profile_rms_deviation",
                     "profile_rms_noise", "failed", "stationary", "energy_balance_ok",
                     "eta_total_plateau", "drift_max_rel", "dissipation_burst_ratio"):
            assert s[name].dims == ("mach", "eta0"), name
        for name in ("failed", "stationary", "eta_total_plateau"):
            assert set(np.unique(s[name])) <= {0, 1}, name
        for name in ("energy_balance_ok", "eta_kin_stationary", "rho_mean_stationary",
                     "timestep_verdict"):  # verdict codes
            assert set(np.unique(s[name])) <= {-1, 0, 1}, name
        assert s["timestep_verdict"].dims == ("component", "mach", "eta0")
        assert s["profile_deviation"].dims == ("mach", "eta0", "y_slab")
        # the imposed shear is followed within 2% even in 2000 steps at N = 256
        assert np.all(np.abs(s["profile_shear_ratio"] - 1) < 0.02), s["profile_shear_ratio"].values
        assert set(np.unique(s["timestep_ok"])) <= {0, 1}
        assert np.all(s["rho_mean"] > 0.5) and np.all(s["accel_kurtosis"] > 1)
        # a plumbing check, not physics (2000 steps at N = 256): eta_diss tracks eta0
        ratio = s["eta_diss"] / s["eta0"]
        assert np.all((ratio > 0.5) & (ratio < 1.5)), ratio.values
        total = s["eta_kin"] + s["eta_pot"] + s["eta_diss"]
        np.testing.assert_allclose(s["eta_total"], total, rtol=1e-10)
        for name in ("git_commit", "code_sha256", "config_sha256"):
            run = s[f"run_{name}"]
            assert run.dims == ("mach", "eta0", "dt_factor", "seed")
            assert all(isinstance(v, str) and v for v in run.values.ravel()), name
        assert all(len(v) == 64 for v in s["run_code_sha256"].values.ravel())
        np.testing.assert_allclose(s["dt_factor"], [0.5, 1.0])
        cut = s["run_transient_cut_index"].values
        assert np.all((cut >= 0) & (cut < 100 // 2 + 1))  # 100 records; cut in the first half
        for key in ("git_commit", "code_sha256", "config_sha256", "config_json", "history",
                    "references", "Conventions", "input_0_sha256"):
            assert key in s.attrs, key


@pytest.mark.workflow
def test_smoke_summary_follows_the_contract(smoke):
    check_summary(smoke)


def check_runs_and_points(where: Path) -> None:
    """Every run wrote a series with its provenance; the time-step table has a row per
    point, seed and component; every rule left a log and a benchmark."""
    results = where / "results/smoke"
    series = sorted((results / "shear").rglob("*.nc"))
    # mach x eta0 x dt factor at one seed, the resolution study's run at kappa 4, the
    # size study's at n_side 12, two replicas and the scheme study's other scheme
    assert len(series) == 2 * 2 * 2 + 1 + 1 + 2 + 1
    with xr.open_dataset(series[0]) as ds:
        assert ds.attrs["sph_kind"] == "series" and "input_0_sha256" in ds.attrs
        assert ds["vx_deviation"].dims == ("time", "y_slab")
        assert ds["pair_count"].dims == ("rdf_time", "r_bin")
    # the run at dt/2 continues from the end of the one at dt, as many steps
    run = results / "shear/lucy/espanol-revenga/summation/n16/kappa3/ma0.1/eta0.01"
    with xr.open_dataset(run / "dt1_seed1.nc") as full, xr.open_dataset(run / "dt0.5_seed1.nc") as half:
        assert half.attrs["start"] == "continued" and full.attrs["start"] == "relaxed"
        assert half.attrs["steps"] == full.attrs["steps"]
        assert half.attrs["input_1_sha256"] == sha256_file(run / "dt1_seed1.nc")
    assert len(sorted((results / "points").rglob("*.nc"))) == 13
    lines = (results / "timestep_check.csv").read_text().splitlines()
    assert lines[0].startswith("mach,eta0,seed,component")
    assert len(lines) == 1 + 2 * 2 * len(CHECKED)
    assert all(line.endswith((",equivalent", ",undecided", ",different")) for line in lines[1:])
    assert len(list((results / "logs").rglob("*.log"))) >= 8 + 8 + 2 + 4
    assert len(list((results / "benchmarks").rglob("*.tsv"))) >= 8 + 8 + 2 + 4


@pytest.mark.workflow
def test_smoke_runs_points_and_checks_exist(smoke):
    check_runs_and_points(smoke)


def check_figures_and_report(where: Path) -> None:
    """Figs. 1-4 and the validation figures as PNG and PDF, and the HTML report with its
    captions."""
    reports = where / "reports/smoke"
    for stem in ("fig1_viscosity", "fig2_accel_pdf", "fig3_kurtosis", "fig4_snapshots",
                 "fig_wave", "fig_profile", "fig_rdf", "fig_kappa", "fig_size", "fig_schemes"):
        assert (reports / f"{stem}.png").read_bytes()[:4] == b"\x89PNG", stem
        assert (reports / f"{stem}.pdf").read_bytes()[:4] == b"%PDF", stem
    run = snakemake(where, "--configfile", "config/smoke.yaml", "--report",
                    str(where / "reports/report.html"))
    assert run.returncode == 0, run.stderr[-3000:]
    html = (where / "reports/report.html").read_text(errors="replace")
    assert "Fig. 1" in html and "QUICK LOOK" in html
    findings = (reports / "findings.html").read_text()
    assert findings.count("<tr>") >= 10 and "eta_diss = eta0" in findings
    assert "eta_pot falls as kappa" in findings  # the resolution claims too
    assert "eta_diss independent of n_side" in findings  # and the size claims
    with xr.open_dataset(where / "results/smoke/wave_summary.nc") as waves:
        assert waves["eta_eff"].dims == ("mach", "eta0") and np.all(waves["eta_eff"] > 0)
    with xr.open_dataset(where / "results/smoke/resolution_summary.nc") as study:
        np.testing.assert_allclose(study["kappa"], [3.0, 4.0])
        assert study["eta_pot"].dims == ("kappa", "mach", "eta0")
        assert np.all(np.isfinite(study["eta_pot"])) and np.all(study["eta_pot_stderr"] > 0)
    with xr.open_dataset(where / "results/smoke/size_summary.nc") as study:
        np.testing.assert_array_equal(study["n_side"], [12, 16])
        assert study["eta_kin"].dims == ("n_side", "mach", "eta0")
        assert np.all(np.isfinite(study["eta_kin"]))
    with xr.open_dataset(where / "results/smoke/scheme_summary.nc") as study:
        # the model's own scheme (the main grid's run) and the study's other one
        assert sorted(study["scheme"].values) == ["cubic/morris/continuity", "lucy/espanol-revenga/summation"]
        assert study["eta_pot"].dims == ("scheme", "mach", "eta0")
        assert np.all(np.isfinite(study["eta_pot"])) and np.all(study["eta_pot_stderr"] > 0)
    other = where / "results/smoke/shear/cubic/morris/continuity/n16/kappa3/ma0.1/eta0.01"
    with xr.open_dataset(other / "dt1_seed1.nc") as series:
        assert (series.attrs["kernel"], series.attrs["viscous_force"]) == ("cubic", "morris")
    with xr.open_dataset(where / "results/smoke/summary.nc") as summary:
        assert summary["rdf"].dims == ("mach", "eta0", "r_bin")
        assert np.all(np.isfinite(summary["rdf"]))
        at = {"mach": 0.1, "eta0": 1e-2}
        assert int(summary["replica_runs"].sel(**at)) == 3  # 2000 steps: not all trusted
        trusted = int(summary["replica_count"].sel(**at))
        assert 0 <= trusted <= 3
        assert np.isfinite(float(summary["eta_total_replica_sd"].sel(**at))) == (trusted >= 2)


@pytest.mark.workflow
def test_smoke_figures_and_report(smoke):
    check_figures_and_report(smoke)


@pytest.mark.workflow
@pytest.mark.parametrize("text, key", [("model: {nside: 32}\n", "model.nside"),
                                       ("shear: {steps: 400}\nshear: {steps: 800}\n",
                                        "the key 'shear' is given twice")])
def test_a_bad_config_stops_snakemake_before_any_job(tmp_path, text, key):
    """The Snakefile runs the config checks (tests/test_config.py holds their table): a
    bad config stops Snakemake before any job with exit code 2 and one line naming the
    key, no traceback."""
    where = workflow_copy(tmp_path)
    (where / "bad.yaml").write_text("campaign: smoke\n" + text)
    run = snakemake(where, "--cores", "1", "--configfile", "config/smoke.yaml", "bad.yaml",
                    timeout=120)
    assert run.returncode == 2
    lines = run.stderr.strip().splitlines()
    assert lines[-1].startswith("config error") and key in lines[-1], run.stderr[-2000:]
    assert "Traceback" not in run.stderr and 'File "' not in run.stderr, run.stderr[-2000:]
    assert not (where / "results").exists()


@pytest.mark.workflow
def test_integral_floats_are_taken_as_the_integers_they_are(tmp_path):
    """steps: 2000.0 (likewise a seed, a bin count) is the integer 2000 in every job's
    command, not a text that fails in the job."""
    where = workflow_copy(tmp_path)
    (where / "floats.yaml").write_text("shear: {steps: 2000.0, sample_every: 100.0}\n"
                                       "seeds: [1.0]\nanalysis: {pdf_bins: 81.0}\n")
    run = snakemake(where, "--dry-run", "--printshellcmds", "--configfile", "config/smoke.yaml",
                    "floats.yaml", timeout=300)
    assert run.returncode == 0, run.stderr[-3000:]
    assert "--steps 2000 " in run.stdout and "--bins 81 " in run.stdout, run.stdout[-3000:]
    assert "2000.0" not in run.stdout and "seed1.0" not in run.stdout


@pytest.mark.workflow
def test_a_target_precision_runs_every_shear_to_it(tmp_path):
    """shear.target_stderr turns every run at dt into a run to that precision (its steps
    the cap); the time-step check's repeats run to their own check (sequential); without
    it, the runs at dt are of fixed length."""
    where = workflow_copy(tmp_path)
    (where / "precise.yaml").write_text("shear: {target_stderr: 0.05, check_every: 1000}\n")
    commands = {}
    for configs in (("config/smoke.yaml",), ("config/smoke.yaml", "precise.yaml")):
        run = snakemake(where, "--dry-run", "--printshellcmds", "--configfile", *configs,
                        timeout=300)
        assert run.returncode == 0, run.stderr[-3000:]
        commands[configs] = [line for line in run.stdout.splitlines() if " --eta0 " in line
                             and "--dt-factor" in line]
    fixed, precise = commands.values()
    repeat = [c for c in fixed if "--dt-factor 1 " not in c]
    assert repeat and all("sph shear-to-equivalence --reference " in c for c in repeat)
    at_dt = [c for c in fixed if c not in repeat]
    assert at_dt and all("sph shear " in c and "precision" not in c for c in at_dt)
    assert len(precise) == len(fixed)
    for c in precise:  # the runs at dt to the precision, the repeats to their check
        assert ("sph shear-to-precision --target-stderr 0.05 --check-every 1000 " in c if
                "--dt-factor 1 " in c else "sph shear-to-equivalence --reference " in c), c


@pytest.mark.workflow
def test_a_fixed_length_repeat_on_request(tmp_path):
    """timestep_check.sequential: false runs every repeat at dt/2 to its steps (sph shear),
    and its check at z = 2 (one look)."""
    where = workflow_copy(tmp_path)
    (where / "fixed.yaml").write_text("timestep_check: {sequential: false}\n")
    run = snakemake(where, "--dry-run", "--printshellcmds", "--configfile", "config/smoke.yaml",
                    "fixed.yaml", timeout=300)
    assert run.returncode == 0, run.stderr[-3000:]
    lines = run.stdout.splitlines()
    assert not any("shear-to-equivalence" in line for line in lines)
    assert any("sph timestep-check" in line and "--looks 1 " in line for line in lines)


@pytest.mark.workflow
def test_a_hostile_title_breaks_nothing(smoke, tmp_path):
    """A title starting with "-", with braces and with mathtext: the figure and findings
    jobs run (a dry run schedules them without a wildcard error; the commands they run
    draw and write), the HTML escapes it, and the report shows it as a literal. On a copy
    of the smoke campaign, which the other tests read as it is."""
    title = "-{x} $x^$ <script>"
    where = Path(shutil.copytree(smoke, tmp_path / "smoke", symlinks=True))
    (where / "hostile.yaml").write_text(f"title: '{title}'\n")
    jobs = dry_run_jobs(where, "config/smoke.yaml", "hostile.yaml")
    assert "findings" in jobs and "figure_viscosity" in jobs
    assert "shear" not in jobs  # the copy is the smoke campaign, complete
    run = snakemake(where, "--cores", "2", "--configfile", "config/smoke.yaml", "hostile.yaml")
    assert run.returncode == 0, run.stderr[-3000:]
    findings = (where / "reports/smoke/findings.html").read_text()
    assert "&lt;script&gt;" in findings and "<script>" not in findings
    run = snakemake(where, "--configfile", "config/smoke.yaml", "hostile.yaml", "--report",
                    str(tmp_path / "report.html"))
    assert run.returncode == 0, run.stderr[-3000:]


def dry_run_jobs(where: Path, *configs: str, env=None) -> dict[str, int]:
    """Jobs per rule that a dry run would execute (empty when nothing is to be done)."""
    run = snakemake(where, "--dry-run", "--configfile", *configs, timeout=300, env=env)
    assert run.returncode == 0, run.stderr[-3000:]
    jobs, table = {}, False
    for line in run.stdout.splitlines():
        words = line.split()
        if words[:2] == ["job", "count"]:
            table = True
        elif table and len(words) == 2 and words[1].isdigit() and words[0] != "total":
            jobs[words[0]] = int(words[1])
        elif table and words[:1] == ["total"]:
            break
    return jobs


@pytest.mark.workflow
def test_nothing_reruns_unless_it_changed(smoke, tmp_path):
    """After a complete run nothing is re-run; a changed production length re-runs the
    shear runs and what depends on them, but neither the prerun nor the warm-up."""
    assert dry_run_jobs(smoke, "config/smoke.yaml") == {}
    (tmp_path / "longer.yaml").write_text("shear: {steps: 2020}\n")
    jobs = dry_run_jobs(smoke, "config/smoke.yaml", str(tmp_path / "longer.yaml"))
    assert jobs.get("shear") == 9 and jobs.get("repeat") == 4 and jobs.get("summarize") == 1
    assert "relax" not in jobs and "warm_numba_cache" not in jobs


FIGURE_RULES = {"figure_viscosity", "figure_accel_pdf", "figure_kurtosis", "figure_snapshots",
                "figure_profile", "figure_wave", "figure_kappa", "figure_rdf", "figure_size",
                "figure_schemes"}
RUN_RULES = {"warm_numba_cache", "relax", "shear", "repeat", "wave"}


@pytest.mark.workflow
@pytest.mark.parametrize("edited, reruns, keeps", [
    # the findings' footer holds the cost of every job before it, the figures' too
    ("campaign/figures.py", FIGURE_RULES | {"cost", "findings"},
     RUN_RULES | {"analyse", "summarize"}),
    # the repeats at dt/2 analyse themselves against the points of the runs at dt to
    # decide where they stop (sequential): a point made again makes them again
    ("analysis/point.py", {"analyse", "summarize", "timestep_check", "findings", "repeat"},
     RUN_RULES - {"repeat"}),
    ("cli/analysis.py", {"analyse", "summarize", "findings", "repeat"}, RUN_RULES - {"repeat"}),
    ("engine/forces.py", RUN_RULES, set()),
])
def test_an_edit_reruns_the_stages_that_run_it(smoke, tmp_path, edited, reruns, keeps):
    """The code fingerprints follow the imports: after the smoke campaign, a comment
    added to one module of a copy of the package (put first on the path) re-runs the
    stages that import it and nothing upstream of them."""
    import os

    import sph
    copy = tmp_path / "pkg" / "sph"
    shutil.copytree(Path(sph.__path__[0]), copy, ignore=shutil.ignore_patterns("__pycache__"))
    env = {**os.environ, "PYTHONPATH": str(copy.parent)}
    assert dry_run_jobs(smoke, "config/smoke.yaml", env=env) == {}
    with open(copy / edited, "a") as f:
        f.write("# an edit\n")
    jobs = set(dry_run_jobs(smoke, "config/smoke.yaml", env=env)) - {"all"}
    assert reruns <= jobs and not jobs & keeps, jobs


def dry_run_priorities(where: Path, *configs: str) -> list[tuple[str, dict, float]]:
    """(rule, wildcards, priority) of every job a dry run would execute."""
    run = snakemake(where, "--dry-run", "--configfile", *configs, timeout=300)
    assert run.returncode == 0, run.stderr[-3000:]
    jobs = []
    for line in run.stdout.splitlines():
        words = line.split()
        if words[:1] == ["rule"]:
            jobs.append([words[1].rstrip(":"), {}, 0.0])
        elif words[:1] == ["wildcards:"]:
            jobs[-1][1] = dict(w.rstrip(",").split("=") for w in words[1:])
        elif words[:1] == ["priority:"]:
            jobs[-1][2] = float(words[1])
    return [tuple(job) for job in jobs]


@pytest.mark.workflow
def test_a_scheme_without_a_density_has_the_summation(tmp_path):
    """A scheme study's model that names no density relaxes and runs with the summation
    density (the schema's default), one that names it with its own."""
    where = workflow_copy(tmp_path)
    (where / "schemes.yaml").write_text(
        "schemes: {models: [{kernel: cubic, viscous_force: morris},\n"
        "  {kernel: cubic, viscous_force: morris, density: continuity}]}\n")
    jobs = dry_run_priorities(where, "config/smoke.yaml", "schemes.yaml")
    densities = {w["density"] for rule, w, _ in jobs
                 if rule == "relax" and (w["kernel"], w["viscous_force"]) == ("cubic", "morris")}
    assert densities == {"summation", "continuity"}


@pytest.mark.workflow
def test_the_costliest_runs_are_scheduled_first(tmp_path):
    """Longest processing time first: a shear run's priority grows with the cost of the
    runs that wait for it (the dt run above the dt/2 run that continues from it, kappa = 4
    above a kappa = 3 run with no run after it, n_side 16 above 12), and a relaxation comes before every run it gates,
    so that no long chain of runs is left to start last."""
    jobs = dry_run_priorities(workflow_copy(tmp_path), "config/smoke.yaml")
    paper = {"kernel": "lucy", "viscous_force": "espanol-revenga", "density": "summation"}
    shears = {tuple(w[k] for k in ("n_side", "kappa", "factor", "mach", "eta0", "seed")): p
              for rule, w, p in jobs
              if rule in ("shear", "repeat") and all(w[k] == v for k, v in paper.items())}
    point = ("0.1", "0.01", "1")
    assert shears[("16", "3", "1", *point)] > shears[("16", "3", "0.5", *point)] > 0
    assert shears[("16", "4", "1", *point)] > shears[("16", "3", "0.5", *point)]
    assert shears[("16", "3", "1", *point)] > shears[("12", "3", "1", *point)]
    relaxations = [(w, p) for rule, w, p in jobs if rule == "relax"]
    assert relaxations
    for w, p in relaxations:
        gated = [q for key, q in shears.items() if key[:2] == (w["n_side"], w["kappa"])]
        assert gated and p > max(gated), (w, p, gated)


def recorded(where: Path, output: Path) -> bool:
    """Snakemake has recorded ``output`` as made by a job that finished (its metadata, named
    by the base64 of the path relative to the working directory)."""
    import base64

    name = base64.urlsafe_b64encode(str(output.relative_to(where)).encode()).decode()
    return ((where / ".snakemake/metadata" / name).exists()
            and not (where / ".snakemake/incomplete" / name).exists())


@pytest.mark.workflow
@pytest.mark.slow
def test_killed_campaign_resumes_from_checkpoints(tmp_path):
    """The whole campaign killed with SIGKILL (a crash: no process can save anything)
    while shear runs are going: only their periodic checkpoints (here every 0.3 s)
    survive. The kill lands on a frozen campaign, so the test knows what it leaves. After ``snakemake --unlock``, the same command with ``--rerun-incomplete``
    (a job may have written its output just before the kill) finishes the campaign: the
    interrupted runs resume from their checkpoints (series attribute resumed = 1) and
    the runs that had finished are not re-run (their files are untouched)."""
    import os
    import signal
    import time

    where = workflow_copy(tmp_path)
    (where / "long.yaml").write_text("shear: {steps: 100000, sample_every: 100, accel_every: 1000}\n"
                                     "snapshots: {points: []}\nresolution: {kappa: []}\n")
    configs = ["--configfile", "config/smoke.yaml", "long.yaml"]
    cmd = [*SNAKEMAKE, "--snakefile", str(where / "Snakefile"), "--directory", str(where),
           "--cores", "2", *configs]
    env = {**os.environ, "SPH_CHECKPOINT_MINUTES": "0.005"}
    proc = subprocess.Popen(cmd, cwd=where, env=env, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL, start_new_session=True)
    shear = where / "results/smoke/shear"
    deadline = time.monotonic() + 600
    # Freeze Snakemake and every job (SIGSTOP), look, and kill only when what is seen is
    # what the kill leaves: a run that Snakemake recorded as complete (its metadata
    # written) and a run under way that saved a checkpoint. Otherwise let them go on.
    while True:
        assert proc.poll() is None and time.monotonic() < deadline
        os.killpg(proc.pid, signal.SIGSTOP)
        old = [p for p in shear.rglob("*.nc") if recorded(where, p)]
        young = list(shear.rglob("*.checkpoint"))
        if old and young:
            break
        os.killpg(proc.pid, signal.SIGCONT)
        time.sleep(0.1)
    os.killpg(proc.pid, signal.SIGKILL)  # snakemake and every job, stopped as they were

    def made_at(path):
        with xr.open_dataset(path) as ds:
            return ds.attrs["time_end"], ds.attrs["wall_seconds"]

    finished = {p: made_at(p) for p in old}
    proc.wait(timeout=60)
    checkpoints = list(shear.rglob("*.checkpoint"))
    assert checkpoints, "no interrupted run left a checkpoint"
    finished = {p: m for p, m in finished.items() if p.exists()}  # kept as complete
    assert finished
    assert snakemake(where, "--unlock", *configs).returncode == 0
    run = snakemake(where, "--cores", "2", "--rerun-incomplete", *configs)
    assert run.returncode == 0, run.stderr[-3000:]
    for path, when in finished.items():
        assert made_at(path) == when, f"{path} was re-run"
    for ckpt in checkpoints:
        series = Path(str(ckpt)[: -len(".checkpoint")])
        with xr.open_dataset(series) as ds:
            assert ds.attrs["resumed"] == 1 and ds.attrs["status"] == "complete"
        assert not ckpt.exists()
