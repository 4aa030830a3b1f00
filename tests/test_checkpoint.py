"""Runs that survive: checkpoints with bit-for-bit resume, blow-up diagnosis, bad files."""

import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

import sph
from sph.errors import RunInterrupted
from sph.run.checkpoint import Checkpointer
from sph.cli import main
from sph.run.health import HealthLimits
from sph.engine.integrate import Integrator

DATA = ("P_xy_kin", "P_xy_pot", "P_xy_diss", "rho_mean", "kinetic_energy", "dissipation",
        "accel_x", "sample_time", "pair_count", "snapshot_x", "snapshot_rho")


@pytest.fixture(scope="module")
def state_file(tmp_path_factory):
    path = tmp_path_factory.mktemp("ckpt") / "relaxed.nc"
    sph.write_dataset(sph.relax(sph.Params(n_side=16, mach=3.0), progress=False), path)
    return path


def shear_command(state, out, *extra):
    return [sys.executable, "-m", "sph", "shear", str(state), "--eta0", "3e-4", "--steps", "30000",
            "--sample-every", "50", "--accel-every", "1000", "--snapshot-every", "10000",
            "--quiet", "--out", str(out), *extra]


def assert_same_data(a, b):
    a, b = sph.read_dataset(a, kind="series"), sph.read_dataset(b, kind="series")
    for name in DATA:
        assert np.array_equal(a[name].values, b[name].values), name


@pytest.fixture(scope="module")
def uninterrupted(state_file, tmp_path_factory):
    out = tmp_path_factory.mktemp("ref") / "series.nc"
    subprocess.run(shear_command(state_file, out, "--no-checkpoint"), check=True)
    return out


def start_and_wait_for_checkpoint(cmd, checkpoint, timeout=120):
    proc = subprocess.Popen(cmd)
    deadline = time.monotonic() + timeout
    while not checkpoint.exists():
        assert proc.poll() is None, "the run ended before its first checkpoint"
        assert time.monotonic() < deadline
        time.sleep(0.02)
    return proc


def saved_steps(checkpoint) -> int:
    """The steps a checkpoint holds (0 while there is none; it is replaced atomically)."""
    try:
        return int(sph.read_dataset(checkpoint, kind="checkpoint").attrs["value_steps"])
    except (sph.FileContractError, KeyError):
        return 0


@pytest.mark.slow
def test_sigkill_after_a_known_checkpoint_then_resume_is_bit_for_bit(state_file, uninterrupted,
                                                                     tmp_path):
    """Killed with SIGKILL (no chance to save) once its checkpoint holds 10000 of the 30000
    steps: frozen there (SIGSTOP) and killed, so the kill never races the run's end. The
    same command resumes from the last checkpoint; the final series equals the
    uninterrupted run's to the bit."""
    out = tmp_path / "series.nc"
    checkpoint = tmp_path / "series.nc.checkpoint"
    cmd = shear_command(state_file, out, "--checkpoint-every", "500")
    proc = start_and_wait_for_checkpoint(cmd, checkpoint)
    deadline = time.monotonic() + 120
    while saved_steps(checkpoint) < 10000:
        assert proc.poll() is None and time.monotonic() < deadline
        time.sleep(0.02)
    proc.send_signal(signal.SIGSTOP)
    assert saved_steps(checkpoint) < 30000
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    assert not out.exists()
    subprocess.run(cmd, check=True)
    assert_same_data(out, uninterrupted)
    assert sph.read_dataset(out).attrs["resumed"] == 1
    assert not (tmp_path / "series.nc.checkpoint").exists()  # cleaned when done


@pytest.mark.slow
def test_sigterm_saves_exits_nonzero_and_resumes(state_file, uninterrupted, tmp_path):
    """SIGTERM: the run saves a checkpoint at once and exits 128 + 15; run again,
    it finishes with the same data as an uninterrupted run."""
    out = tmp_path / "series.nc"
    cmd = shear_command(state_file, out, "--checkpoint-minutes", "0.005")
    proc = start_and_wait_for_checkpoint(cmd, tmp_path / "series.nc.checkpoint")
    proc.send_signal(signal.SIGTERM)
    assert proc.wait(timeout=60) == 128 + signal.SIGTERM
    subprocess.run(cmd, check=True)
    assert_same_data(out, uninterrupted)


def test_checkpoint_of_another_run_is_refused(state_file, tmp_path, capsys):
    state = sph.read_dataset(state_file)
    ckpt = Checkpointer(tmp_path / "c.nc", every_steps=100)
    sph.shear(state, sph.state_params(state, eta0=1e-3), steps=200, sample_every=50,
              progress=False, checkpoint=ckpt)
    with pytest.raises(sph.FileContractError, match="checkpoint of another run"):
        sph.shear(state, sph.state_params(state, eta0=2e-3), steps=200, sample_every=50,
                  progress=False, checkpoint=ckpt)


def test_a_damaged_checkpoint_is_named_with_the_way_out(state_file, tmp_path):
    """A checkpoint without one of its variables, or truncated, is refused in one line
    that says it is the checkpoint and that deleting it starts afresh."""
    state = sph.read_dataset(state_file)
    params = sph.state_params(state, eta0=1e-3)
    path = tmp_path / "c.nc"
    sph.shear(state, params, steps=200, sample_every=50, progress=False,
              checkpoint=Checkpointer(path, every_steps=100))
    saved = sph.read_dataset(path)
    saved.drop_vars("x").to_netcdf(tmp_path / "dropped.nc")
    with pytest.raises(sph.FileContractError, match="incomplete or damaged.*delete it"):
        sph.shear(state, params, steps=200, sample_every=50, progress=False,
                  checkpoint=Checkpointer(tmp_path / "dropped.nc"))
    (tmp_path / "cut.nc").write_bytes(path.read_bytes()[:1000])
    with pytest.raises(sph.FileContractError, match="^the checkpoint .*delete it to start"):
        sph.shear(state, params, steps=200, sample_every=50, progress=False,
                  checkpoint=Checkpointer(tmp_path / "cut.nc"))


def test_relaxation_interrupted_and_resumed_equals_uninterrupted(tmp_path):
    """The prerun, stopped by SIGTERM between cycles and resumed from its
    checkpoint, gives the same state to the bit."""
    params = sph.Params(n_side=16, mach=0.1)
    reference = sph.relax(params, progress=False)

    class SignalAtFirstSave(Checkpointer):
        """Sends SIGTERM to this process right after its first periodic save: the run
        stops at the end of the next cycle, a known point."""

        def save(self, payload, steps):
            super().save(payload, steps)
            if not hasattr(self, "signalled"):
                self.signalled = steps
                os.kill(os.getpid(), signal.SIGTERM)

    ckpt = SignalAtFirstSave(tmp_path / "relax.ckpt", every_steps=1, every_seconds=0)
    with pytest.raises(RunInterrupted):
        sph.relax(params, progress=False, checkpoint=ckpt, calm_tol=1e-12, max_steps=10**7)
    assert ckpt.path.exists() and ckpt.signalled > 0
    with pytest.raises(sph.FileContractError, match="another run"):
        sph.relax(params, progress=False, checkpoint=ckpt)  # other calm_tol: other run
    resumed = sph.relax(params, progress=False, checkpoint=Checkpointer(tmp_path / "none"))
    for name in ("x", "y", "vx", "vy"):
        assert np.array_equal(resumed[name].values, reference[name].values)


def test_blow_up_is_diagnosed_and_the_partial_series_kept(state_file, tmp_path, capsys):
    """A run leaving the density bounds stops with step, particle, quantity and a
    likely cause; the CLI keeps the partial series, marked failed."""
    state = sph.read_dataset(state_file)
    with pytest.raises(sph.SimulationError, match=r"density of particle \d+ is") as err:
        sph.shear(state, sph.state_params(state, eta0=1e-4), steps=5000, sample_every=50,
                  progress=False, limits=HealthLimits(density=(0.9, 1.02)))
    assert "at step" in str(err.value) and "dt =" in str(err.value)
    partial = err.value.partial
    assert partial.attrs["status"] == "failed" and partial.sizes["time"] < 100
    # NaN through the CLI
    bad = state.copy(deep=True)
    bad["vx"].values[7] = np.nan
    bad.attrs["sph_kind"] = "state"
    path = tmp_path / "nan.nc"
    bad.to_netcdf(path)
    assert main(["shear", str(path), "--eta0", "1e-3", "--steps", "100", "--out",
                         str(tmp_path / "s.nc"), "--quiet"]) == 2
    assert "non-finite" in capsys.readouterr().err


def test_a_particle_that_lost_its_neighbours_is_no_blow_up(state_file):
    """A particle alone has its self density 5 rho0 / (pi kappa^2) (0.18 rho0 at kappa =
    3): the default limits let it be (clustered states at Ma 3 make such particles in
    sane runs), a lower bound above it names it, and a density above 5 rho0 still stops
    the run."""
    from sph.engine.integrate import Integrator
    from sph.run.timestep import choose_time_step
    from sph.run.health import diagnose
    state = sph.read_dataset(state_file)
    params = sph.state_params(state, eta0=1e-2)
    engine = Integrator(sph.run.engine_setup.engine_setup(params), state["x"].values,
                        state["y"].values, state["vx"].values, state["vy"].values)
    engine.measure()
    self_density = 5.0 / (np.pi * params.kappa**2)
    engine.d[3] = self_density * params.rho0 / params.mass
    step = choose_time_step(params)
    assert self_density == pytest.approx(0.177, abs=1e-3)
    assert diagnose(engine, params, step, HealthLimits(), dt_force_min=np.inf) is None
    found = diagnose(engine, params, step, HealthLimits(density=(0.2, 5.0)),
                     dt_force_min=np.inf)
    assert f"particle {engine.ids[3]} is 0.177 rho0, below the bound 0.2" in found
    engine.d[3] = 6.0 * params.rho0 / params.mass
    assert "above the bound 5" in diagnose(engine, params, step, HealthLimits(),
                                           dt_force_min=np.inf)


@pytest.fixture
def poisoned(monkeypatch):
    """Runs in which particle 5's velocity turns NaN at the third block of steps."""
    from sph.engine.integrate import Integrator
    original = Integrator.advance
    calls = {"n": 0}

    def advance(self, n_steps, dt, stress_every=1):
        calls["n"] += 1
        if calls["n"] == 3:
            self.vx[5] = np.nan
        return original(self, n_steps, dt, stress_every)

    monkeypatch.setattr(Integrator, "advance", advance)


def test_diagnosis_names_nan_particle_and_keeps_partial_series(state_file, tmp_path, capsys,
                                                               poisoned):
    """A NaN that appears during a run (here: injected into one particle's
    velocity after the first records) is caught at the next record; the CLI
    writes OUT.failed.nc with status 'failed' and exits 1."""
    out = tmp_path / "s.nc"
    assert main(["shear", str(state_file), "--eta0", "1e-3", "--steps", "500",
                         "--sample-every", "50", "--out", str(out), "--quiet"]) == 1
    err = capsys.readouterr().err
    assert "of particle" in err and "at step 150" in err
    failed = sph.read_dataset(f"{out}.failed.nc", kind="series")
    assert failed.attrs["status"] == "failed" and failed.sizes["time"] == 2
    assert not out.exists()


def test_on_failure_record_writes_the_partial_series_as_the_output(state_file, tmp_path,
                                                                  capsys, poisoned):
    """With --on-failure record (what the campaign uses) a run that blows up writes its
    partial series to OUT, marked status = failed with the diagnosis, leaves no
    checkpoint and exits 0, so that the campaign goes on and marks the point."""
    out = tmp_path / "s.nc"
    assert main(["shear", str(state_file), "--eta0", "1e-3", "--steps", "500",
                 "--sample-every", "50", "--checkpoint-every", "50", "--on-failure", "record",
                 "--out", str(out), "--quiet"]) == 0
    assert "marked status = failed" in capsys.readouterr().err
    failed = sph.read_dataset(out, kind="series")
    assert failed.attrs["status"] == "failed" and "of particle" in failed.attrs["failure"]
    assert failed.sizes["time"] == 2
    assert not (tmp_path / "s.nc.checkpoint").exists()


def test_truncated_or_corrupt_files_are_refused(state_file, tmp_path):
    data = state_file.read_bytes()
    truncated = tmp_path / "truncated.nc"
    truncated.write_bytes(data[: len(data) // 2])
    with pytest.raises(sph.FileContractError, match="not a readable netCDF file"):
        sph.read_dataset(truncated, kind="state")
    incomplete = tmp_path / "incomplete.nc"
    sph.read_dataset(state_file).drop_vars("vy").to_netcdf(incomplete)
    with pytest.raises(sph.FileContractError, match="without vy"):
        sph.read_dataset(incomplete, kind="state")


@pytest.mark.parametrize("density, stress_every", [("summation", 1), ("continuity", 1),
                                                   ("summation", 10)])
def test_engine_saved_mid_run_continues_bit_for_bit(density, stress_every):
    """An integrator restored from :meth:`save` halfway through 400 steps at Ma 3 (list
    rebuilds and reorders on the way) ends where the uninterrupted one does, to the bit
    (in the same blocks of steps: the skin adapts at their ends):
    with the continuity density too, whose densities are a state that the save holds and
    every reorder carries; with the stress summed at every 10th step, its last block's
    observables and the count of steps summed too."""
    params = sph.Params(n_side=16, mach=3.0, eta0=3e-4, density=density)
    rng = np.random.default_rng(7)
    x, y = sph.run.lattice.perturbed_lattice(params, 0.3, rng)
    vx, vy = params.c_s * rng.standard_normal((2, params.n_particles))
    dt = sph.run.timestep.choose_time_step(params).dt
    whole = Integrator(sph.run.engine_setup.engine_setup(params), x, y, vx, vy)
    halves = Integrator(sph.run.engine_setup.engine_setup(params), x, y, vx, vy)
    for engine in (whole, halves):
        engine.advance(200, dt, stress_every)
    last = whole.advance(200, dt, stress_every)
    resumed = Integrator.restore(sph.run.engine_setup.engine_setup(params), halves.save())
    assert np.array_equal(resumed.advance(200, dt, stress_every), last)
    assert resumed.rebuilds > 1 and resumed.summed_steps == whole.summed_steps
    for name in ("x", "vx", "d", "fx", "ids"):
        assert np.array_equal(getattr(resumed, name), getattr(whole, name)), name


@pytest.mark.parametrize("blocks_before_save", [1, 2])
def test_engine_saved_while_building_the_pairs_at_every_step_continues_bit_for_bit(
        blocks_before_save, tmp_path):
    """In the kinetic regime (Ma 3, eta0 = 1e-5, peculiar velocities of 3 c_s) the list
    lasts about a step and the engine builds the pairs inside h at every step instead.
    Saved (through a checkpoint file) when it has just chosen that (1 block of 200 steps)
    or while in it (2), and restored, it ends where the uninterrupted run does, to the
    bit."""
    params = sph.Params(n_side=16, mach=3.0, eta0=1e-5)
    rng = np.random.default_rng(5)
    x, y = sph.run.lattice.perturbed_lattice(params, 0.3, rng)
    vx, vy = 3.0 * params.c_s * rng.standard_normal((2, params.n_particles))
    dt = sph.run.timestep.choose_time_step(params).dt
    whole = Integrator(sph.run.engine_setup.engine_setup(params), x, y, vx, vy)
    halves = Integrator(sph.run.engine_setup.engine_setup(params), x, y, vx, vy)
    for _ in range(blocks_before_save):
        whole.advance(200, dt)
        halves.advance(200, dt)
    assert halves.direct and halves.lists_direct == (blocks_before_save == 2)
    whole.advance(200, dt)
    checkpoint = Checkpointer(tmp_path / "run.ckpt.nc")
    checkpoint.save(halves.save(), halves.steps)
    resumed = Integrator.restore(sph.run.engine_setup.engine_setup(params), checkpoint.load())
    resumed.advance(200, dt)
    assert resumed.lists_direct
    for name in ("x", "vx", "d", "fx", "ids"):
        assert np.array_equal(getattr(resumed, name), getattr(whole, name)), name
