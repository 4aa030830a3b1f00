"""Runs to a target precision: where they stop, and the test that stops them."""

import numpy as np
import pytest
import xarray as xr

import sph
from sph.analysis.point import analyse_run
from sph.analysis.precision import PreciseEnough, precision
from sph.cli import main
from sph.errors import ParameterError
from sph.run.checkpoint import Checkpointer

CAP, SAMPLE_EVERY, CHECK_EVERY = 60000, 20, 2000


@pytest.fixture(scope="module")
def precise_run(relaxed_small_ma3):
    """N = 16^2 at Ma 3, eta0 = 0.01, to 5% of |eta_total| (measured: it stops at 22,000
    of the 60,000 steps it may take, at 0.13%: the plateaus of the blocking are the
    last to come)."""
    params = sph.state_params(relaxed_small_ma3, eta0=0.01)
    return sph.shear(relaxed_small_ma3, params, steps=CAP, sample_every=SAMPLE_EVERY,
                     stop_when=PreciseEnough(0.05), check_every=CHECK_EVERY, progress=False)


def test_a_run_stops_at_the_first_check_where_it_is_precise(precise_run):
    """It stops early, at a check, with the records of the steps it ran; what it recorded
    passes the test (and the analysis finds the same precision), one check earlier it
    did not."""
    attrs = precise_run.attrs
    assert attrs["stop_reason"] == "precision" and attrs["steps_run"] < CAP
    assert attrs["steps_run"] % CHECK_EVERY == 0
    assert precise_run.time.size == attrs["steps_run"] // SAMPLE_EVERY
    largest, trusted = precision(precise_run)
    assert trusted and largest <= 0.05
    point = analyse_run(precise_run)
    for c in ("kin", "pot", "diss", "total"):
        assert float(point[f"eta_{c}_stderr"].squeeze()) <= 0.05 * abs(float(point["eta_total"].squeeze()))
    assert int(point["stationary"].squeeze()) == 1
    earlier = precise_run.isel(time=slice(0, (attrs["steps_run"] - CHECK_EVERY) // SAMPLE_EVERY))
    largest, trusted = precision(earlier)
    assert not (trusted and largest <= 0.05)


def test_a_run_killed_and_resumed_stops_where_it_would_have(relaxed_small_ma3, precise_run,
                                                            tmp_path):
    """Killed at the check where it stops (its last checkpoint is from the check before:
    a check comes before the checkpoint of its step), the run resumed makes that check
    again and stops at the same step with the same records, bit for bit."""
    class Killed(Exception):
        pass

    target, calls = PreciseEnough(0.05), []
    stopping_check = precise_run.attrs["steps_run"] // CHECK_EVERY

    def dies_at_the_stopping_check(series):
        calls.append(series.time.size)
        if len(calls) == stopping_check:
            raise Killed
        return target(series)
    dies_at_the_stopping_check.description = target.description  # the same run's checkpoint

    params = sph.state_params(relaxed_small_ma3, eta0=0.01)
    run = dict(steps=CAP, sample_every=SAMPLE_EVERY, check_every=CHECK_EVERY, progress=False)
    path = tmp_path / "run.checkpoint"
    with pytest.raises(Killed):
        sph.shear(relaxed_small_ma3, params, stop_when=dies_at_the_stopping_check,
                  checkpoint=Checkpointer(path, every_steps=CHECK_EVERY), **run)
    resumed = sph.shear(relaxed_small_ma3, params, stop_when=target,
                        checkpoint=Checkpointer(path, every_steps=CHECK_EVERY), **run)
    assert resumed.attrs["resumed"] == 1
    assert resumed.attrs["steps_run"] == precise_run.attrs["steps_run"]
    for name in ("P_xy_kin", "P_xy_pot", "P_xy_diss"):
        np.testing.assert_array_equal(resumed[name].values, precise_run[name].values)


def test_a_run_that_cannot_reach_its_target_runs_to_the_cap(relaxed_small_ma3):
    """1e-4 of |eta_total| is out of reach in 10,000 steps: the run takes them all and
    says so."""
    params = sph.state_params(relaxed_small_ma3, eta0=0.01)
    series = sph.shear(relaxed_small_ma3, params, steps=10000, sample_every=SAMPLE_EVERY,
                       stop_when=PreciseEnough(1e-4), check_every=CHECK_EVERY, progress=False)
    assert series.attrs["stop_reason"] == "steps" and series.attrs["steps_run"] == 10000
    assert series.time.size == 10000 // SAMPLE_EVERY
    assert "0.0001 |eta_total|" in series.attrs["stop_when"]


def synthetic(n: int, drift: float = 0.0, seed: int = 1) -> xr.Dataset:
    """A series of n records whose stress parts are white noise of 0.1% about -1, -2 and
    -3 (shear rate 1), the total drifting by ``drift`` over the series."""
    rng = np.random.default_rng(seed)
    ramp = drift * np.linspace(-0.5, 0.5, n)
    parts = {c: -mean + 1e-3 * mean * rng.standard_normal(n) - ramp / 3
             for c, mean in (("kin", 1.0), ("pot", 2.0), ("diss", 3.0))}
    return xr.Dataset({f"P_xy_{c}": ("time", v) for c, v in parts.items()},
                      attrs={"shear_rate": 1.0, "eta0": 3.0, "rho0": 1.0})


def test_the_test_trusts_a_standard_error_only_with_a_plateau_and_no_drift():
    """White noise of 3000 records: errors of 2e-5 of |eta_total|, trusted. The first 30
    records of it: too few for blocking to find a plateau (the error is a lower bound),
    not trusted however small. The 3000 with a drift of 10% of eta_total: not stationary,
    not trusted."""
    largest, trusted = precision(synthetic(3000))
    assert trusted and largest < 1e-4
    assert not precision(synthetic(3000).isel(time=slice(0, 30)))[1]
    assert not precision(synthetic(3000, drift=0.6))[1]
    assert PreciseEnough(1e-3)(synthetic(3000)) == "precision"
    assert PreciseEnough(1e-6)(synthetic(3000)) is None


@pytest.mark.parametrize("target", [0, 0.0, 1.0, 1.5, -0.1, float("nan"), True, "0.1"])
def test_a_target_outside_0_1_is_refused(target):
    with pytest.raises(ParameterError, match="target_stderr"):
        PreciseEnough(target)


def test_the_command_runs_to_its_target(relaxed_small_ma3, tmp_path):
    """``sph shear-to-precision`` hands its target and checks to the run: the series
    records them and why it stopped."""
    state, series = tmp_path / "state.nc", tmp_path / "series.nc"
    sph.write_dataset(relaxed_small_ma3, state)
    assert main(["shear-to-precision", str(state), "--eta0", "0.01", "--steps", "4000",
                 "--sample-every", "20", "--target-stderr", "0.5", "--check-every", "1000",
                 "--out", str(series), "--quiet", "--no-checkpoint"]) == 0
    attrs = sph.read_dataset(series).attrs
    assert attrs["check_every"] == 1000 and "0.5 |eta_total|" in attrs["stop_when"]
    assert attrs["stop_reason"] in ("precision", "steps") and attrs["steps_run"] % 1000 == 0
