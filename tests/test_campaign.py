"""The analysis of runs and the campaign steps on synthetic series with known answers (no simulation needed)."""

import json

import numpy as np
import pytest
import xarray as xr

from sph.analysis.point import analyse_run
from sph.campaign.config import config_error_message, normalise_numbers
from sph.campaign.summary import summarize
from sph.campaign.timestep_check import CHECKED, timestep_check, timestep_table
from sph.errors import ConfigError

SHEAR_RATE = 1.0


SLABS = (np.arange(16) + 0.5) / 16


def fake_series(eta_parts, *, n=4000, transient=0, seed=0, dt_factor=1.0, mach=3.0, eta0=1e-3,
                profile=lambda y: 0.0 * y, accel_sd=lambda t: 1.0, particles=50):
    """A series whose P_xy parts have means -eta_x * shear_rate plus white noise; the
    total carries an extra decaying transient of ``transient`` records. The velocity
    deviation of each slab is ``profile(y)`` plus white noise of sd 1e-3; the a_x samples
    of ``particles`` particles at each of 200 times are Gaussian with sd ``accel_sd(t)``."""
    rng = np.random.default_rng(seed)
    time = np.arange(1, n + 1) * 0.1
    data = {}
    for k, (name, eta) in enumerate(zip(("kin", "pot", "diss"), eta_parts)):
        data[f"P_xy_{name}"] = ("time", -eta * SHEAR_RATE + 1e-3 * rng.standard_normal(n))
    if transient:
        data["P_xy_kin"][1][:] += 0.2 * np.exp(-np.arange(n) / transient)
    data["dissipation"] = ("time", np.full(n, sum(eta_parts)))
    data["rho_mean"] = ("time", 1.0 + 1e-3 * rng.standard_normal(n))
    data["kinetic_energy"] = ("time", 0.01 + 1e-4 * rng.standard_normal(n))
    data["step"] = ("time", np.arange(1, n + 1) * 10)
    data["vx_deviation"] = (("time", "y_slab"),
                            profile(SLABS) + 1e-3 * rng.standard_normal((n, SLABS.size)))
    samples = 200
    sample_times = np.linspace(time[0], time[-1], samples)
    data["accel_x"] = ("sample", (rng.standard_normal((samples, particles))
                                  * np.vectorize(accel_sd)(sample_times)[:, None]).ravel())
    data["velocity_x"] = ("sample", rng.standard_normal(samples * particles))
    data["sample_time"] = ("sample", np.repeat(sample_times, particles))
    data["pair_count"] = (("rdf_time", "r_bin"), rng.poisson(50.0, (samples, 30)))
    attrs = {"sph_kind": "series", "shear_rate": SHEAR_RATE, "box_length": 1.0, "mach": mach,
             "eta0": eta0, "dt_factor": dt_factor, "seed": 1, "dt": 1e-3 * dt_factor,
             "n_side": 16, "n_particles": 256, "spacing": 1 / 16, "kappa": 3.0, "gamma": 7.0,
             "kernel": "lucy", "viscous_force": "espanol-revenga",
             "density": "summation", "h": 0.1875,
             "c_s": 1 / 3, "rho0": 1.0, "steps": 10 * n, "sample_every": 10, "accel_every": 10,
             "git_commit": "abc", "code_sha256": "0" * 64, "config_sha256": "1" * 64}
    coords = {"time": time, "y_slab": SLABS, "rdf_time": sample_times,
              "r_bin": (np.arange(30) + 0.5) * attrs["h"] / 30}
    return xr.Dataset(data, coords=coords, attrs=attrs)


def test_analyse_run_recovers_known_viscosities():
    """Means of white-noise series (sd 1e-3, 4000 records): within 5 standard errors
    (se about 1.6e-5); the Gaussian accelerations have kurtosis 3 within 0.2."""
    point = analyse_run(fake_series((0.01, 0.02, 0.03)))
    for name, eta in (("eta_kin", 0.01), ("eta_pot", 0.02), ("eta_diss", 0.03),
                      ("eta_total", 0.06), ("eta_energy", 0.06)):
        value = float(point[name].squeeze())
        error = float(point[f"{name}_stderr"].squeeze())
        assert abs(value - eta) <= 5 * max(error, 1e-12), (name, value, error)
    assert abs(float(point["accel_kurtosis"].squeeze()) - 3.0) < 0.2
    assert point["accel_pdf"].dims == ("mach", "eta0", "dt_factor", "seed", "a_bin")


def test_samples_are_cut_after_their_own_transient():
    """a_x with sd 4 over the first 5% of the run (the start-up of the shear) and 1 after,
    while the stress has no transient: pooled, the samples would have a kurtosis of
    about 3 (0.05 * 256 + 0.95) / (0.05 * 16 + 0.95)^2 = 13.5. The samples are cut by MSER
    after the start-up, so the kurtosis and its factor within a time are 3 (to 0.3: the
    jackknife error is about 0.1 for 9500 samples) and the factor across times near 1."""
    point = analyse_run(fake_series((0.01, 0.02, 0.03),
                                    accel_sd=lambda t: 4.0 if t < 20.0 else 1.0)).squeeze()
    # the cut is the last discarded sample time: the last one before t = 20 (every 2.01)
    assert float(point["transient_cut_time"]) < 18.0 < float(point["sample_cut_time"]) < 20.0
    assert float(point["accel_kurtosis"]) == pytest.approx(3.0, abs=0.3)
    assert float(point["accel_kurtosis_within"]) == pytest.approx(3.0, abs=0.3)
    assert float(point["accel_kurtosis_across"]) == pytest.approx(1.0, abs=0.05)
    assert point["rdf"].dims == ("r_bin",) and np.isfinite(point["rdf"]).all()


def test_velocity_profile_recovers_a_known_deviation():
    """A bent profile, deviation 0.02 cos(2 pi y / L) plus a slope of 0.05 shear_rate
    (white noise sd 1e-3 per slab and record, 4000 records: se about 1.6e-5): the shear
    ratio is 1.05 within 5 standard errors, the rms deviation over V0 = 1/2 that of the
    known profile within 1e-3, far above the noise level; a straight profile's rms is
    at the noise level (within a factor 3)."""
    def bent(y):
        return 0.02 * np.cos(2 * np.pi * y) + 0.05 * (y - 0.5)  # the cosine has no slope

    point = analyse_run(fake_series((0.01, 0.02, 0.03), profile=bent))
    ratio, error = (float(point[n].squeeze()) for n in ("profile_shear_ratio",
                                                        "profile_shear_ratio_stderr"))
    assert abs(ratio - 1.05) <= 5 * error and error < 1e-3
    expected = np.sqrt(np.mean(bent(SLABS) ** 2)) / 0.5
    assert float(point["profile_rms_deviation"].squeeze()) == pytest.approx(expected, abs=1e-3)
    assert float(point["profile_rms_noise"].squeeze()) < 1e-3
    np.testing.assert_allclose(point["profile_deviation"].squeeze(), bent(SLABS) / 0.5, atol=1e-3)
    straight = analyse_run(fake_series((0.01, 0.02, 0.03)))
    rms, noise = (float(straight[n].squeeze()) for n in ("profile_rms_deviation",
                                                         "profile_rms_noise"))
    assert noise / 3 < rms < 3 * noise


def test_transient_is_cut_and_recorded():
    """A transient decaying over 200 records (amplitude 200 noise sd) is cut past ~3 decays."""
    point = analyse_run(fake_series((0.01, 0.02, 0.03), transient=200))
    cut = int(point["transient_cut_index"].squeeze())
    assert cut >= 600
    assert float(point["transient_cut_time"].squeeze()) == pytest.approx(cut * 0.1)
    assert abs(float(point["eta_total"].squeeze()) - 0.06) < 5e-4


def test_timestep_check_and_summary():
    """Equal viscosities at both dt are equivalent; a shift of eta_pot by 15% of itself (150
    standard errors, beyond its 10% margin) is different and named; the summary keeps both
    points and every component's verdict."""
    runs = []
    for eta0, shift in ((1e-3, 0.0), (1e-2, 3e-3)):
        for factor in (1.0, 0.5):
            parts = (0.01, 0.02 + (shift if factor == 0.5 else 0.0), 0.03)
            runs.append(analyse_run(fake_series(parts, seed=int(factor * 10) + int(eta0 * 1e4),
                                                          dt_factor=factor, eta0=eta0)))
    points = xr.combine_by_coords(runs, combine_attrs="drop_conflicts")
    check = timestep_check(points, dt_factor=0.5)
    assert check["timestep_ok"].sel(mach=3.0, eta0=1e-3) == 1
    assert check["timestep_ok"].sel(mach=3.0, eta0=1e-2) == 0
    assert int(check["timestep_verdict"].sel(component="eta_pot", mach=3.0, eta0=1e-2)) == -1
    assert int(check["timestep_verdict"].sel(component="eta_diss", mach=3.0, eta0=1e-2)) == 1
    assert "eta_pot different" in str(check["timestep_failed"].sel(mach=3.0, eta0=1e-2).values)
    table = timestep_table(points, check)
    assert table.count("\n") == 1 + 2 * len(CHECKED) and ",different" in table
    summary = summarize(points, check, {"campaign": "test"})
    assert summary.attrs["sph_kind"] == "summary"
    assert summary["eta_total"].dims == ("mach", "eta0")
    assert summary["timestep_verdict"].dims == ("component", "mach", "eta0")
    assert json.loads(summary.attrs["config_json"]) == {"campaign": "test"}
    assert summary["run_git_commit"].dims == ("mach", "eta0", "dt_factor", "seed")


def test_replicas_give_their_spread_beside_the_blocking_errors():
    """Two more seeds of the point at eta0 = 1e-2: the summary counts 3 replicas there and
    gives the standard deviation of their three means (ddof 1) and the rms of their three
    blocking errors, exactly; at eta0 = 1e-3, one run, both are NaN. The means of the
    summary stay those of the grid's own seed."""
    runs = [analyse_run(fake_series((0.01, 0.02, 0.03), seed=k, dt_factor=f, eta0=e))
            for k, (e, f) in enumerate([(1e-3, 1.0), (1e-3, 0.5), (1e-2, 1.0), (1e-2, 0.5)])]
    points = xr.combine_by_coords(runs, combine_attrs="drop_conflicts")
    extra = [analyse_run(fake_series((0.01, 0.02, 0.03), seed=10 + k, eta0=1e-2))
             .assign_coords(seed=[k]) for k in (2, 3)]
    replicas = xr.combine_by_coords(extra, combine_attrs="drop_conflicts")
    summary = summarize(points, timestep_check(points, dt_factor=0.5), {}, replicas=replicas)
    at = {"mach": 3.0, "eta0": 1e-2}
    three = [float(p["eta_pot"].squeeze()) for p in (runs[2], *extra)]
    errors = [float(p["eta_pot_stderr"].squeeze()) for p in (runs[2], *extra)]
    assert int(summary["replica_count"].sel(**at)) == 3
    assert float(summary["eta_pot_replica_sd"].sel(**at)) == pytest.approx(np.std(three, ddof=1))
    assert float(summary["eta_pot_run_stderr"].sel(**at)) == pytest.approx(
        np.sqrt(np.mean(np.square(errors))))
    assert np.isnan(float(summary["eta_pot_replica_sd"].sel(mach=3.0, eta0=1e-3)))
    assert float(summary["eta_pot"].sel(**at)) == float(runs[2]["eta_pot"].squeeze())


def test_config_messages_name_key_value_and_allowed():
    """Schema errors in plain words, and the cross-key rules of check_config."""
    jsonschema = pytest.importorskip("jsonschema")
    schema = {"type": "object", "additionalProperties": False,
              "properties": {"eta0": {"type": "array", "minItems": 1,
                                      "items": {"type": "number", "exclusiveMinimum": 0}}}}
    def message(config):
        error = jsonschema.exceptions.best_match(jsonschema.Draft202012Validator(schema).iter_errors(config))
        return config_error_message(error)
    assert message({"eta0": [0.1, 0.0]}) == "config error: eta0[1] = 0.0 is not allowed: it must be > 0"
    assert "unknown key eta" in message({"eta": [1]})
    assert "at least 1 entr" in message({"eta0": []})
    assert "write 1.0e-5" in message({"eta0": ["1e-5"]})


def test_a_blown_up_run_is_marked_failed_and_the_rest_is_drawn(tmp_path):
    """A run that blew up (status failed, the partial series of ``sph shear --on-failure
    record``) gives a point marked run_failed; its time-step check fails, the summary
    marks it failed, the findings that need it are undecided naming the blow-up, and the
    figures are drawn."""
    from sph.campaign import figures
    from sph.analysis.findings import paper_findings

    runs = []
    for eta0 in (1e-3, 1e-2):
        for factor in (1.0, 0.5):
            series = fake_series((0.01, 0.02, 0.03), seed=int(eta0 * 1e4 + factor * 10),
                                 dt_factor=factor, eta0=eta0)
            if eta0 == 1e-2 and factor == 1.0:
                series = series.isel(time=slice(0, 300))
                series.attrs.update(status="failed", failure="at step 3000: density below 0.2")
            runs.append(analyse_run(series))
    assert int(runs[2]["run_failed"].squeeze()) == 1 and int(runs[0]["run_failed"].squeeze()) == 0
    assert "density" in str(runs[2]["failure"].squeeze().values)
    points = xr.combine_by_coords(runs, combine_attrs="drop_conflicts")
    check = timestep_check(points, dt_factor=0.5)
    assert check["timestep_ok"].sel(mach=3.0, eta0=1e-2) == 0
    assert check["timestep_ok"].sel(mach=3.0, eta0=1e-3) == 1
    summary = summarize(points, check, {})
    assert summary["failed"].sel(mach=3.0, eta0=1e-2) == 1
    assert summary["failed"].sel(mach=3.0, eta0=1e-3) == 0
    verdicts = {f.claim: f.verdict for f in paper_findings(summary)}
    small = verdicts["Ma 3: |eta_kin| < 0.1% of eta0 for eta0 in [1e-2, 1]"]
    assert small.startswith("undecided") and "eta0 = 0.01 (blew up)" in small, small
    healthy = summarize(points.where(points["eta0"] < 5e-3, drop=True),
                        check.sel(eta0=[1e-3]), {})
    assert not any("blew up" in f.verdict for f in paper_findings(healthy))
    for fig in (figures.fig1(summary), figures.fig3(summary), figures.fig_profile(summary),
                figures.fig2(summary, 3.0, [1e-3, 1e-2])):
        figures.save(fig, [tmp_path / "f.png"])


def test_a_drifting_run_is_not_stationary():
    """eta_pot drifting linearly by 20% of eta_total (60% of itself) over the run (4000
    records, noise se ~ 2e-5 per half) is flagged: the halves of the kept window differ by
    half the drift over it (the transient cut may take part of the run), far beyond 3
    standard errors and eta_pot's 10% margin; the same series without drift passes."""
    steady = analyse_run(fake_series((0.01, 0.02, 0.03)))
    assert int(steady["stationary"].squeeze()) == 1
    drifting = fake_series((0.01, 0.02, 0.03))
    drifting["P_xy_pot"] -= 0.012 * np.linspace(-0.5, 0.5, drifting.sizes["time"])
    point = analyse_run(drifting)
    assert int(point["stationary"].squeeze()) == 0
    assert int(point["eta_pot_stationary"].squeeze()) == -1
    kept = int(point["records_kept"].squeeze()) / drifting.sizes["time"]
    assert float(point["drift_max_rel"].squeeze()) == pytest.approx(0.1 * kept, rel=0.1)


def test_energy_balance_and_dissipation_bursts_are_flagged():
    """A dissipation rate equal to the stress power holds the energy balance (1); one 30%
    higher breaks it (-1); one 3% above a noisy eta_total (error 1.3% of it), on the 3%
    margin, leaves it undecided (0); 1% of the records
    100 times the median are bursts (ratio 100 against the threshold 10)."""
    point = analyse_run(fake_series((0.01, 0.02, 0.03)))
    assert int(point["energy_balance_ok"].squeeze()) == 1
    assert float(point["dissipation_burst_ratio"].squeeze()) == pytest.approx(1.0)
    hot = fake_series((0.01, 0.02, 0.03))
    hot["dissipation"] *= 1.3
    assert int(analyse_run(hot)["energy_balance_ok"].squeeze()) == -1
    noisy = fake_series((0.01, 0.02, 0.03))
    noisy["P_xy_kin"] += 0.05 * np.random.default_rng(5).standard_normal(noisy.sizes["time"])
    measured = float(analyse_run(noisy)["eta_total"].squeeze())
    noisy["dissipation"][:] = 1.03 * measured  # exactly on the margin, +- 2 sigma about it
    assert int(analyse_run(noisy)["energy_balance_ok"].squeeze()) == 0
    bursts = fake_series((0.01, 0.02, 0.03))
    bursts["dissipation"][::100] *= 100.0
    assert float(analyse_run(bursts)["dissipation_burst_ratio"].squeeze()) == pytest.approx(100.0)


def _pair(shift, *, parts=(0.01, 0.02, 0.03), shifted=1, bursts=False, noise=0.0):
    """Points at dt and dt/2 of one (mach, eta0); part ``shifted`` (0 kin, 1 pot, 2 diss) at
    dt/2 moved by ``shift``; ``noise`` more white noise on that part in both runs."""
    runs = []
    for factor in (1.0, 0.5):
        moved = [p + (shift if factor == 0.5 and k == shifted else 0.0) for k, p in enumerate(parts)]
        series = fake_series(moved, seed=int(factor * 10), dt_factor=factor)
        name = ("P_xy_kin", "P_xy_pot", "P_xy_diss")[shifted]
        series[name] += noise * np.random.default_rng(int(factor * 7)).standard_normal(
            series.sizes["time"])
        if bursts and factor == 0.5:
            series["dissipation"][::100] *= 100.0
        runs.append(analyse_run(series))
    return xr.combine_by_coords(runs, combine_attrs="drop_conflicts")


def _verdict(points, component):
    check = timestep_check(points, dt_factor=0.5)
    return int(check["timestep_verdict"].sel(component=component).squeeze()), check


@pytest.mark.parametrize("shift, noise, expected", [
    (1e-3, 0.0, 1),   # 5% of eta_pot, 50 sigma: equivalent within its 10% margin
    (4e-3, 0.0, -1),  # 20%: different
    (2e-3, 0.0, 0),   # on the margin: undecided
    (4e-3, 0.4, 0),   # the audit: a large error bar no longer lets 20% pass
])
def test_timestep_check_is_an_equivalence_test(shift, noise, expected):
    """Errors here are about 2e-5 (eta_pot 0.02, margin 10% = 2e-3) unless noise is added."""
    code, check = _verdict(_pair(shift, noise=noise), "eta_pot")
    assert code == expected, check["timestep_failed"].values
    assert int(check["timestep_ok"].squeeze()) == int(expected == 1)


def test_a_component_is_judged_against_its_own_size():
    """The audit: in the kinetic regime (eta_total 500 times eta_diss) a 20% change of
    eta_diss passed, scaled by |eta_total|. Against its own size it is different, while
    eta_kin (unchanged) stays equivalent."""
    points = _pair(0.006, parts=(15.0, 0.02, 0.03), shifted=2)
    assert _verdict(points, "eta_diss")[0] == -1
    assert _verdict(points, "eta_kin")[0] == 1


def test_bursts_or_a_drifting_small_dt_run_fail_the_check():
    """Bursts of dissipation in the dt/2 run make every component different; a dt/2 run
    whose eta_pot drifts leaves that component undecided at best."""
    code, check = _verdict(_pair(0.0, bursts=True), "eta_diss")
    assert code == -1 and "dissipation bursts at small dt" in str(check["timestep_failed"].values)
    points = _pair(0.0)
    points["eta_pot_stationary"].loc[{"dt_factor": 0.5}] = -1
    assert _verdict(points, "eta_pot")[0] == 0
    table = timestep_table(points, timestep_check(points, dt_factor=0.5))
    assert "rel_diff" in table.splitlines()[0] and "margin" in table.splitlines()[0]


def test_numbers_are_normalised_by_the_schema():
    """An integral float where the schema wants an integer becomes that integer, in lists
    and nested mappings; a float elsewhere stays; a non-finite number is refused by key."""
    schema = {"properties": {"shear": {"properties": {"steps": {"type": "integer"}}},
                             "seeds": {"items": {"type": "integer"}},
                             "eta0": {"items": {"type": "number"}}}}
    config = {"shear": {"steps": 2000.0}, "seeds": [1.0, 2], "eta0": [1.0, 0.5]}
    normalise_numbers(config, schema)
    assert config == {"shear": {"steps": 2000}, "seeds": [1, 2], "eta0": [1.0, 0.5]}
    assert type(config["shear"]["steps"]) is int and type(config["eta0"][0]) is float
    with pytest.raises(ConfigError, match=r"eta0\[1\] = inf is not allowed"):
        normalise_numbers({"eta0": [0.1, float("inf")]}, schema)


def test_a_replica_that_blew_up_is_left_out_of_the_spread():
    """The audit: a blown-up replica entered replica_sd and made the replica row disagree.
    Of three runs at eta0 = 1e-2, the one marked failed (its mean 10 times off) is left
    out: 2 trusted of 3 runs, and the spread is that of the other two."""
    runs = [analyse_run(fake_series((0.01, 0.02, 0.03), seed=k, dt_factor=f, eta0=1e-2))
            for k, f in enumerate((1.0, 0.5))]
    points = xr.combine_by_coords(runs, combine_attrs="drop_conflicts")
    extra = []
    for k in (2, 3):
        series = fake_series((0.01, 0.2 if k == 3 else 0.02, 0.03), seed=10 + k, eta0=1e-2)
        if k == 3:
            series.attrs.update(status="failed", failure="at step 30000: density above 5 rho0")
        extra.append(analyse_run(series).assign_coords(seed=[k]))
    replicas = xr.combine_by_coords(extra, combine_attrs="drop_conflicts")
    summary = summarize(points, timestep_check(points, dt_factor=0.5), {}, replicas=replicas)
    at = {"mach": 3.0, "eta0": 1e-2}
    assert int(summary["replica_runs"].sel(**at)) == 3
    assert int(summary["replica_count"].sel(**at)) == 2
    two = [float(p["eta_pot"].squeeze()) for p in (runs[0], extra[0])]
    assert float(summary["eta_pot_replica_sd"].sel(**at)) == pytest.approx(np.std(two, ddof=1))


@pytest.mark.parametrize("text, words", [
    ("shear: {steps: 400}\nshear: {sample_every: 20, accel_every: 100}\n",
     "the key 'shear' is given twice, at lines 1 and 2"),
    ("eta0: [1.0e-3]\nmach: [3.0]\neta0: [1.0e-2]\n", "the key 'eta0' is given twice, at lines 1 and 3"),
    ("shear:\n  steps: 400\n  steps: 800\n", "the key 'steps' is given twice, at lines 2 and 3"),
])
def test_a_config_with_a_key_twice_is_refused(tmp_path, text, words):
    """YAML's loaders keep the last of two equal keys; the config loader refuses them,
    naming the key and both lines. A file with each key once passes."""
    from sph.campaign.config import refuse_duplicate_keys
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    with pytest.raises(ConfigError, match=words):
        refuse_duplicate_keys(path)
    path.write_text("shear: {steps: 400, sample_every: 20}\neta0: [1.0e-3]\n")
    refuse_duplicate_keys(path)
