"""netCDF contract, provenance, atomic writes, and the command line."""

import os
import signal
import stat
import subprocess
import sys

import numpy as np
import pytest

import sph
from sph.cli import main
from sph.data.provenance import sha256_file

SERIES_VARS = {"P_xy_kin", "P_xy_pot", "P_xy_diss", "rho_mean", "kinetic_energy",
               "dissipation", "accel_x"}
PARAM_ATTRS = {"eta0", "mach", "c_s", "n_particles", "kappa", "kernel", "viscous_force", "h",
               "dt", "gamma", "shear_rate", "rho0", "box_length", "seed", "steps"}
PROVENANCE = {"sph_version", "git_commit", "git_dirty", "config_json", "config_sha256",
              "python_version", "numpy_version", "numba_version", "xarray_version",
              "netcdf4_version", "platform", "cpu_model", "llvm_cpu",
              "cpu_vector_extensions", "time_start", "time_end", "wall_seconds",
              "command_line", "history", "source", "references", "Conventions",
              "input_0_sha256"}


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("cli")
    state, series = tmp / "relaxed.nc", tmp / "series.nc"
    assert main(["relax", "--mach", "3", "--n-side", "12", "--out", str(state), "--quiet"]) == 0
    assert main(["shear", str(state), "--eta0", "0.01", "--steps", "200", "--sample-every",
                 "20", "--accel-every", "100", "--snapshot-every", "200", "--out", str(series),
                 "--quiet"]) == 0
    return state, series


@pytest.fixture(scope="module")
def inputs(files, tmp_path_factory):
    """The inputs of the bad-input rows, made once (the rows only read them): the state and
    series, two points of the series, and states and series edited to be wrong."""
    state, series = files
    tmp = tmp_path_factory.mktemp("inputs")
    paths = {name: tmp / f"{name}.nc" for name in ("point", "point2", "edited", "few",
                                                   "nomach", "old", "other", "outside")}
    assert main(["analyse", str(series), "--out", str(paths["point"])]) == 0
    assert main(["analyse", str(series), "--bins", "41", "--out", str(paths["point2"])]) == 0
    ds = sph.read_dataset(state)
    # a series without a final state; a state of another model; edited, cut, without its
    # Mach number; positions outside the box
    sph.read_dataset(series).drop_vars(["final_x", "final_y", "final_vx", "final_vy"]).to_netcdf(
        paths["old"])
    ds.assign_attrs(gamma=3.0).to_netcdf(paths["other"])
    ds.assign_attrs(n_side="abc").to_netcdf(paths["edited"])
    ds.isel(particle=slice(0, 100)).to_netcdf(paths["few"])
    ds.drop_attrs(deep=False).assign_attrs({k: v for k, v in ds.attrs.items()
                                            if k != "mach"}).to_netcdf(paths["nomach"])
    ds.assign(x=ds["x"] * 1e6).to_netcdf(paths["outside"])
    return {"state": state, "series": series, **paths}


def test_series_follows_the_contract(files):
    state, series = files
    ds = sph.read_dataset(series, kind="series")
    assert SERIES_VARS <= set(ds.data_vars)
    assert ds.P_xy_diss.dims == ("time",) and ds.accel_x.dims == ("sample",)
    assert ds.sizes["time"] == 10 and ds.sizes["sample"] == 2 * 144
    assert ds.snapshot_rho.dims == ("snapshot", "particle")
    assert PARAM_ATTRS | PROVENANCE <= set(ds.attrs)
    assert ds.attrs["eta0"] == 0.01 and ds.attrs["n_particles"] == 144
    assert ds.attrs["input_0_sha256"] == sha256_file(state)
    assert "10.1103/PhysRevE.82.046702" in ds.attrs["references"]
    assert np.all(np.isfinite(ds.P_xy_diss.values))


def test_state_records_relaxation_criteria(files):
    ds = sph.read_dataset(files[0], kind="state")
    assert ds.attrs["relax_lattice_order_final"] * 144 < ds.attrs["relax_order_tol"]
    assert ds.attrs["relax_v_rms_final"] < ds.attrs["relax_calm_tol"] * ds.attrs["c_s"]
    assert ds.relax_lattice_order.dims == ("cycle",)


def test_info_prints_parameters_and_provenance(files, capsys):
    assert main(["info", str(files[1])]) == 0
    out = capsys.readouterr().out
    for word in ("series", "eta0 = 0.01", "git_commit", "config_sha256", "P_xy_kin"):
        assert word in out


@pytest.mark.parametrize("argv, words", [
    (["shear", "{state}", "--eta0", "0", "--steps", "10", "--out", "{tmp}/x.nc"], "eta0 = 0.0"),
    (["shear", "{tmp}/missing.nc", "--eta0", "1", "--steps", "10", "--out", "{tmp}/x.nc"],
     "no such file"),
    (["shear", "{series}", "--eta0", "1", "--steps", "10", "--out", "{tmp}/x.nc"],
     "expected a state file"),
    (["shear", "{state}", "--eta0", "1", "--steps", "10", "--continue-from", "{state}", "--out",
      "{tmp}/x.nc"], "expected a series file"),
    (["shear", "{state}", "--eta0", "1e-3", "--steps", "20", "--sample-every", "10",
      "--continue-from", "{old}", "--out", "{tmp}/x.nc"], "has no final state"),
    (["shear", "{other}", "--eta0", "1e-3", "--steps", "20", "--sample-every", "10",
      "--continue-from", "{series}", "--out", "{tmp}/x.nc"], "of the series to continue"),
    (["shear", "{state}", "--eta0", "1", "--steps", "15", "--sample-every", "10", "--out",
      "{tmp}/x.nc"], "multiple of sample_every"),
    (["shear", "{state}", "--eta0", "1", "--steps", "20", "--sample-every", "10",
      "--stress-every", "3", "--out", "{tmp}/x.nc"], "stress_every = 3 is not allowed: it must "
     "divide sample_every = 10"),
    (["shear", "{state}", "--eta0", "1", "--steps", "20", "--sample-every", "10",
      "--stress-every", "0", "--out", "{tmp}/x.nc"], "stress_every = 0"),
    (["shear-to-precision", "{state}", "--eta0", "1e-3", "--steps", "200", "--target-stderr",
      "0", "--out", "{tmp}/x.nc"], "target_stderr = 0.0"),
    (["shear-to-precision", "{state}", "--eta0", "1e-3", "--steps", "200", "--target-stderr",
      "0.1", "--sample-every", "20", "--check-every", "30", "--out", "{tmp}/x.nc"],
     "check_every = 30"),
    (["relax", "--mach", "-1", "--out", "{tmp}/x.nc"], "mach = -1.0"),
    (["relax", "--mach", "1", "--n-side", "3", "--out", "{tmp}/x.nc"], "n_side = 3"),
    (["relax", "--mach", "1", "--kappa", "9", "--n-side", "12", "--out", "{tmp}/x.nc"],
     "kappa = 9.0"),
    *[(["shear", "{state}", "--eta0", "1e-3", "--steps", "20", "--sample-every", "10",
        "--dt-factor", f, "--out", "{tmp}/x.nc"], "dt_factor") for f in ("0", "-1", "nan", "2")],
    (["timestep-check", "{point}", "--dt-factor", "0.5", "--out", "{tmp}/x.nc", "--csv",
      "{tmp}/x.csv"], "no runs at dt_factor = 0.5"),
    (["summarize", "{point}", "--timestep", "{point}", "--out", "{tmp}/x.nc"],
     "expected a timestep_check file"),
    (["study-summary", "{point}", "--over", "kappa", "--config-json", "{{bad", "--out", "{tmp}/x.nc"],
     "--config-json is not valid JSON"),
    (["figures", "fig1", "--summary", "{point}", "--out", "{tmp}/x.xyz"], "one of"),
    (["shear", "{edited}", "--eta0", "1e-3", "--steps", "20", "--sample-every", "10", "--out",
      "{tmp}/x.nc"], "model attributes are not valid"),
    (["shear", "{few}", "--eta0", "1e-3", "--steps", "20", "--sample-every", "10", "--out",
      "{tmp}/x.nc"], "needs 144"),
    (["shear", "{nomach}", "--eta0", "1e-3", "--steps", "20", "--sample-every", "10", "--out",
      "{tmp}/x.nc"], "the state has no attribute mach"),
    (["shear", "{outside}", "--eta0", "1e-3", "--steps", "20", "--sample-every", "10", "--out",
      "{tmp}/x.nc"], "outside the box [0, 1]"),
    (["analyse", "{series}", "--span", "1e-300", "--out", "{tmp}/x.nc"], "span = 1e-300"),
    (["shear", "{state}", "--eta0", "1e300", "--steps", "20", "--out", "{tmp}/x.nc"],
     "eta0 = 1e+300"),
    (["relax", "--mach", "1e-300", "--out", "{tmp}/x.nc"], "mach = 1e-300"),
    (["relax", "--mach", "1e300", "--out", "{tmp}/x.nc"], "mach = 1e+300"),
    (["relax", "--mach", "1", "--n-side", "100000", "--out", "{tmp}/x.nc"], "n_side = 100000"),
    (["relax", "--mach", "1", "--dim", "4", "--out", "{tmp}/x.nc"],
     "dimension = 4 is not allowed: one of 2, 3"),
    (["relax", "--mach", "1", "--dim", "3", "--n-side", "200", "--out", "{tmp}/x.nc"],
     "n_side = 200 is not allowed: n_side <= 161 in 3D"),
    (["relax", "--mach", "1", "--kernel", "gauss", "--out", "{tmp}/x.nc"],
     "kernel = 'gauss' is not allowed: one of lucy, cubic, quintic, wendland-c2"),
    (["relax", "--mach", "1", "--viscous-force", "dpd", "--out", "{tmp}/x.nc"],
     "viscous_force = 'dpd' is not allowed: one of espanol-revenga, espanol-revenga-3d, morris, monaghan"),
    (["relax", "--mach", "3", "--n-side", "8", "--max-steps", "5", "--out", "{tmp}/x.nc"],
     "max_steps = 5"),
    (["shear", "{state}", "--eta0", "1e-3", "--steps", "20", "--sample-every", "10",
      "--checkpoint-minutes", "nan", "--out", "{tmp}/x.nc"], "--checkpoint-minutes = nan"),
    (["shear", "{state}", "--eta0", "1e-3", "--steps", "20", "--sample-every", "10",
      "--checkpoint-minutes", "1e-300", "--out", "{tmp}/x.nc"], "--checkpoint-minutes = 1e-300"),
    (["shear", "{state}", "--eta0", "1e-3", "--steps", "20", "--sample-every", "10",
      "--checkpoint-every", "-1", "--out", "{tmp}/x.nc"], "--checkpoint-every = -1"),
    (["analyse", "{series}", "--bins", "0", "--out", "{tmp}/x.nc"], "bins = 0"),
    (["analyse", "{series}", "--span", "-1", "--out", "{tmp}/x.nc"], "span = -1.0"),
    (["info", "{tmp}"], "is a folder, not a file"),
    (["wave", "{state}", "--eta0", "1e-2", "--max-steps", "0", "--out", "{tmp}/x.nc"],
     "max_steps = 0"),
    (["shear-to-equivalence", "{state}", "--eta0", "0.01", "--steps", "200", "--sample-every",
      "10", "--dt-factor", "0.5", "--reference", "{series}", "--out", "{tmp}/x.nc"],
     "expected a point file"),
    (["shear-to-equivalence", "{state}", "--eta0", "0.01", "--steps", "200", "--sample-every",
      "10", "--dt-factor", "0.5", "--reference", "{point}", "--looks", "0", "--out",
      "{tmp}/x.nc"], "looks = 0"),
    (["shear-to-equivalence", "{state}", "--eta0", "0.02", "--steps", "200", "--sample-every",
      "10", "--dt-factor", "0.5", "--reference", "{point}", "--out", "{tmp}/x.nc"],
     "--reference: its eta0 = 0.01 is not this run's eta0 = 0.02"),
    (["timestep-check", "{point}", "--dt-factor", "0.5", "--looks", "0", "--out",
      "{tmp}/x.nc", "--csv", "{tmp}/x.csv"], "looks = 0"),
    (["timestep-check", "{point}", "--dt-factor", "0.25", "--out",
      "{tmp}/x.nc", "--csv", "{tmp}/x.csv"], "no runs at dt_factor = 0.25"),
    (["timestep-check", "{point}", "{series}", "--dt-factor", "0.5", "--out", "{tmp}/x.nc",
      "--csv", "{tmp}/x.csv"], "expected a point file"),
    (["timestep-check", "{point}", "{point2}", "--dt-factor", "0.5", "--out", "{tmp}/x.nc",
      "--csv", "{tmp}/x.csv"], "do not combine into one grid"),
])
def test_bad_input_gets_a_clear_error(files, inputs, tmp_path, capsys, argv, words):
    """Exit 2, one line naming what is wrong, no traceback, no output."""
    capsys.readouterr()
    argv = [a.format(tmp=tmp_path, **inputs) for a in argv]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert words in err and "Traceback" not in err and err.count("\n") == 1, err
    assert not (tmp_path / "x.nc").exists() and not (tmp_path / "x.csv").exists()


#: outputs that would destroy data or cannot be written: argv (with {state}, {series}, {tmp}
#: and {copy}, a copy of the state to overwrite), words of the one-line refusal
NEVER_LOST = [
    (["shear", "{copy}", "--eta0", "1e-2", "--steps", "20", "--sample-every", "10",
      "--checkpoint", "{tmp}/c1.nc", "--out", "{tmp}/c1.nc"], "--out and --checkpoint are the same"),
    (["shear", "{copy}", "--eta0", "1e-2", "--steps", "20", "--sample-every", "10",
      "--out", "{copy}"], "is also the input state"),
    (["analyse", "{copy}", "--out", "{copy}"], "is also the input series"),
    (["shear", "{state}", "--eta0", "1e-2", "--steps", "20", "--sample-every", "10",
      "--continue-from", "{copy}", "--out", "{copy}"], "is also the input --continue-from"),
    (["relax", "--mach", "3", "--n-side", "8", "--out", "{copy}/x.nc"], "is a file, not a folder"),
    (["relax", "--mach", "3", "--n-side", "8", "--out", "{tmp}"], "is a folder"),
    (["relax", "--mach", "3", "--n-side", "8", "--out", "{tmp}/link.nc"],
     "is a symbolic link (to "),
    (["relax", "--mach", "3", "--n-side", "8", "--out", "{tmp}/pipe"],
     "is a named pipe, not a regular file"),
    (["analyse", "{series}", "--out", "{tmp}/c3.nc.lock"], "another output's lock or checkpoint"),
    (["analyse", "{series}", "--out", "{tmp}/c3.nc.checkpoint"],
     "another output's lock or checkpoint"),
    (["relax", "--mach", "3", "--n-side", "8", "--out", "{tmp}/" + "a" * 240 + ".nc"],
     "the file name is 243 bytes, too long: at most 231"),
    (["relax", "--mach", "3", "--n-side", "8", "--out", "{tmp}/bad\udcff.nc"],
     "the file name is not valid UTF-8 text"),
]


@pytest.mark.parametrize("argv, words", NEVER_LOST)
def test_no_output_overwrites_an_input_or_goes_nowhere(files, tmp_path, capsys, argv, words):
    """Each is refused before any work with exit 2 and one line that names the option,
    no traceback, the input byte for byte unchanged, and a link or a pipe under the
    output's name left as it was (an atomic write would have replaced it)."""

    state, series = files
    copy = tmp_path / "copy.nc"
    copy.write_bytes(state.read_bytes())
    (tmp_path / "link.nc").symlink_to(copy)
    os.mkfifo(tmp_path / "pipe")
    argv = [a.format(state=state, series=series, tmp=tmp_path, copy=copy) for a in argv]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert words in err and "Traceback" not in err and err.count("\n") == 1, err
    assert copy.read_bytes() == state.read_bytes()
    assert (tmp_path / "link.nc").is_symlink() and (tmp_path / "pipe").is_fifo()
    assert not (tmp_path / "c1.nc").exists()
    assert not [p for p in tmp_path.iterdir() if p.name.endswith((".lock", ".checkpoint"))]


@pytest.mark.skipif(os.geteuid() != 0, reason="making a character device (mknod) needs root")
def test_a_device_under_the_output_name_is_left_alone(files, tmp_path, capsys):
    """--out naming a character device (a copy of /dev/full) is refused in one line, and
    the device stays a device: an atomic write would have replaced it with a file."""
    device = tmp_path / "full"
    os.mknod(device, stat.S_IFCHR | 0o600, os.makedev(1, 7))
    assert main(["relax", "--mach", "3", "--n-side", "8", "--out", str(device)]) == 2
    err = capsys.readouterr().err
    assert "is a character device" in err and err.count("\n") == 1, err
    assert stat.S_ISCHR(device.lstat().st_mode)


@pytest.mark.parametrize("checkpoint", [[], ["--no-checkpoint"]], ids=["checkpoint", "none"])
def test_a_second_run_on_the_same_output_is_refused_naming_the_first(files, tmp_path,
                                                                     checkpoint):
    """While one run writes OUT, another with the same OUT is refused with the holder's
    process named, with or without checkpoints (the lock is the output's, not the
    checkpoint's). SIGTERM stops the first with 128 + 15 whether it comes while the run
    loads or while it steps, and OUT is free again: no lock file is left."""
    state, _ = files
    out = tmp_path / "same.nc"
    command = [sys.executable, "-m", "sph", "shear", str(state), "--eta0", "1e-2",
               "--sample-every", "20", "--quiet", *checkpoint, "--out", str(out), "--steps"]
    first = subprocess.Popen(command + ["40000"])
    try:
        for _ in range(600):  # the lock is taken before the run starts
            if (tmp_path / "same.nc.lock").exists() and (tmp_path / "same.nc.lock").read_text():
                break
            subprocess.run(["sleep", "0.05"])
        second = subprocess.run(command + ["20"], capture_output=True, text=True)
        assert second.returncode == 2
        assert f"being written by process {first.pid}" in second.stderr
    finally:
        first.terminate()
        first.wait(timeout=60)
    assert first.returncode == 128 + signal.SIGTERM
    assert not (tmp_path / "same.nc.lock").exists()


@pytest.mark.parametrize("sent", [signal.SIGTERM, signal.SIGINT], ids=["SIGTERM", "Ctrl-C"])
def test_a_signal_while_a_run_loads_leaves_no_lock_and_no_output(files, tmp_path, sent):
    """SIGTERM or Ctrl-C (SIGINT) as soon as the lock is taken (the run is still loading):
    exit 128 + the signal, one line naming it, no traceback, no lock file and no output."""
    state, _ = files
    out = tmp_path / "early.nc"
    run = subprocess.Popen([sys.executable, "-m", "sph", "shear", str(state), "--eta0", "1e-2",
                            "--steps", "40000", "--quiet", "--out", str(out)],
                           stderr=subprocess.PIPE, text=True)
    lock = tmp_path / "early.nc.lock"
    while run.poll() is None and not (lock.exists() and lock.read_text()):
        subprocess.run(["sleep", "0.01"])
    run.send_signal(sent)
    err = run.communicate(timeout=60)[1]
    assert run.returncode == 128 + sent, err
    assert sent.name in err and "Traceback" not in err and err.count("\n") == 1, err
    assert not lock.exists() and not out.exists()


def test_a_stopped_run_without_checkpoints_says_nothing_was_kept(files, tmp_path):
    """SIGTERM while a --no-checkpoint run steps: exit 128 + 15, and the one line says that
    no checkpoint was kept (not that one was saved to None), with no output left."""
    state, _ = files
    out = tmp_path / "gone.nc"
    run = subprocess.Popen([sys.executable, "-m", "sph", "shear", str(state), "--eta0", "1e-2",
                            "--steps", "400000", "--sample-every", "20", "--no-checkpoint",
                            "--out", str(out)], stderr=subprocess.PIPE, text=True)
    for line in run.stderr:  # the progress lines: the run is stepping
        if "step" in line:
            break
    run.terminate()
    err = run.communicate(timeout=60)[1]
    assert run.returncode == 128 + signal.SIGTERM, err
    assert "None" not in err and "no checkpoint" in err.lower() and "Traceback" not in err, err
    assert not out.exists() and not (tmp_path / "gone.nc.lock").exists()


def test_numba_threads_that_numba_cannot_take_are_refused(files):
    """NUMBA_NUM_THREADS=0 (numba fails at import) is refused in one line naming it."""
    state, _ = files
    run = subprocess.run([sys.executable, "-m", "sph", "info", str(state)], capture_output=True,
                         text=True, env={**os.environ, "NUMBA_NUM_THREADS": "0"})
    assert run.returncode == 2, run.stderr
    assert "NUMBA_NUM_THREADS = '0'" in run.stderr and run.stderr.count("\n") == 1, run.stderr
    assert "Traceback" not in run.stderr


@pytest.mark.slow
def test_sigterm_while_numba_compiles_stops_the_command_at_once(files, tmp_path):
    """SIGTERM while numba compiles the engine (an empty cache): the command exits 128 + 15
    within seconds, with one line and no lock or output left. An exception raised in the
    handler used to be swallowed inside the compiler, and the process went on."""
    import time

    state, _ = files
    out = tmp_path / "compiling.nc"
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path / "cold-cache")}
    run = subprocess.Popen([sys.executable, "-m", "sph", "shear", str(state), "--eta0", "1e-2",
                            "--steps", "200", "--sample-every", "20", "--quiet", "--out",
                            str(out)], stderr=subprocess.PIPE, text=True, env=env)
    cache = tmp_path / "cold-cache"
    while run.poll() is None and not cache.exists():  # numba has begun to compile
        time.sleep(0.01)
    time.sleep(0.5)
    sent = time.monotonic()
    run.terminate()
    err = run.communicate(timeout=60)[1]
    assert run.returncode == 128 + signal.SIGTERM, err
    assert time.monotonic() - sent < 5, "the command went on after SIGTERM"
    assert "SIGTERM" in err and "Traceback" not in err and "Exception ignored" not in err, err
    assert not (tmp_path / "compiling.nc.lock").exists() and not out.exists()
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".compiling")]


def test_a_bad_checkpoint_interval_in_the_environment_is_refused_by_runs_only(
        files, tmp_path, capsys, monkeypatch):
    """SPH_CHECKPOINT_MINUTES=abc: --help still works, a run exits 2 naming the variable."""
    state, _ = files
    monkeypatch.setenv("SPH_CHECKPOINT_MINUTES", "abc")
    with pytest.raises(SystemExit) as done:
        main(["shear", "--help"])
    assert done.value.code == 0
    capsys.readouterr()
    assert main(["shear", str(state), "--eta0", "1e-3", "--steps", "20", "--sample-every", "10",
                 "--out", str(tmp_path / "x.nc")]) == 2
    err = capsys.readouterr().err
    assert "SPH_CHECKPOINT_MINUTES = 'abc'" in err and err.count("\n") == 1, err
    assert not (tmp_path / "x.nc").exists()


def test_a_time_step_beyond_the_run_limits_is_a_loud_warning(tmp_path, capsys):
    """--dt 0.04 at Ma 3, eta0 = 1e-5, N = 16^2: the flow speeds up until dt is hundreds of
    times its flow limit; the run finishes, the file says so and stderr warns."""
    state, out = tmp_path / "state.nc", tmp_path / "fast.nc"
    assert main(["relax", "--mach", "3", "--n-side", "16", "--out", str(state), "--quiet"]) == 0
    capsys.readouterr()
    assert main(["shear", str(state), "--eta0", "1e-5", "--dt", "0.04", "--steps", "4000",
                 "--sample-every", "20", "--out", str(out), "--quiet"]) == 0
    err = capsys.readouterr().err
    assert "warning: dt = 0.04 exceeded the stability limits" in err, err
    attrs = sph.read_dataset(out).attrs
    assert attrs["dt_within_run_limits"] == 0 and attrs["dt_limit_flow_min"] < 0.04


def test_unreadable_state_is_refused(tmp_path, capsys):
    bad = tmp_path / "bad.nc"
    bad.write_bytes(b"not netcdf at all")
    assert main(["shear", str(bad), "--eta0", "1", "--steps", "10", "--out",
                 str(tmp_path / "x.nc")]) == 2
    assert "not a readable netCDF file" in capsys.readouterr().err


def test_write_is_atomic(tmp_path, monkeypatch):
    """A write that fails half-way leaves neither the target nor a temporary file."""
    import xarray as xr
    ds = xr.Dataset({"a": ("x", np.arange(3.0))})

    def broken(self, path, **kwargs):
        open(path, "wb").write(b"partial")
        raise OSError("disk full")

    monkeypatch.setattr(xr.Dataset, "to_netcdf", broken)
    with pytest.raises(OSError):
        sph.write_dataset(ds, tmp_path / "out.nc")
    assert list(tmp_path.iterdir()) == []


def test_module_entry_point_and_help():
    out = subprocess.run([sys.executable, "-m", "sph", "shear", "--help"], capture_output=True,
                         text=True, check=True).stdout
    for option in ("--eta0", "--steps", "--dt-factor", "--sample-every", "mass/(length time)"):
        assert option in out


def test_a_reader_that_goes_away_is_not_an_error(files):
    """sph info F | true: the reader is gone before the first line is written, so every
    write meets a closed pipe; no BrokenPipeError traceback, and sph exits 0 (pipefail)."""
    state, _ = files
    run = subprocess.run(f"set -o pipefail; '{sys.executable}' -m sph info '{state}' | true",
                         shell=True, capture_output=True, text=True, executable="/bin/bash")
    assert run.returncode == 0 and "Traceback" not in run.stderr, run.stderr
