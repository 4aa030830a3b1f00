"""Independent checks of the viscosity: shear-wave decay, and the resolution findings
(the paper's other findings: tests/test_findings.py)."""

import numpy as np
import pytest
import xarray as xr

import sph
from sph.analysis.statistics import fit_decay
from sph.analysis.findings import resolution_findings
from sph.run.wave import shear_wave


def test_fit_decay_recovers_a_known_rate_and_flags_oscillation():
    """An exact exponential with 1% noise: the fitted rate within 3 of its standard
    errors; a damped cosine (an elastic response) is flagged, not fitted."""
    rng = np.random.default_rng(2)
    t = np.linspace(0, 3, 200)
    a = np.exp(-1.7 * t) + rng.normal(0, 0.002, t.size)
    fit = fit_decay(t, a, noise=0.002)
    assert fit.valid and abs(fit.rate - 1.7) < 3 * fit.rate_stderr + 1e-3
    ringing = np.exp(-0.3 * t) * np.cos(6 * t)
    bad = fit_decay(t, ringing, noise=0.002)
    assert bad.oscillating and not bad.valid and "oscillat" in bad.reason


@pytest.mark.slow
def test_shear_wave_gives_the_input_viscosity_at_large_eta0():
    """A transverse wave in a relaxed N = 24^2 fluid at Ma 0.1, eta0 = 0.2: the decay
    rate gives eta_eff = rho0 rate / k^2 within 15% of eta0 + eta_pot, the viscosity
    the stress tensor measures at large eta0 (eta_pot ~ 10% of eta0): the wave
    feels the implicit part too. Tolerance: finite amplitude, finite N and the
    density excess of the self term."""
    params = sph.Params(n_side=24, mach=0.1, eta0=0.2)
    state = sph.relax(params, progress=False)
    wave = shear_wave(state, params, decay_times=1.5, progress=False)
    k = wave.attrs["wave_number"]
    fit = fit_decay(wave.time.values, wave.amplitude_sin.values,
                    noise=float(np.std(wave.amplitude_cos.values)))
    assert fit.valid, fit.reason
    eta_eff = params.rho0 * fit.rate / k**2
    assert 0.9 * params.eta0 < eta_eff < 1.35 * params.eta0


def _resolution(pot, diss, **flags):
    """A resolution study over kappa 2.5 ... 5 at Ma 0.1, eta0 = 0.1 with errors 0.005 eta0;
    ``flags`` (name: values over kappa) replace the all-good run flags."""
    kappa = np.array([2.5, 3.0, 4.0, 5.0])
    ds = xr.Dataset(coords={"kappa": kappa, "mach": [0.1], "eta0": [0.1]})
    for name, ratio in (("eta_pot", pot), ("eta_diss", diss)):
        ds[name] = (("kappa", "mach", "eta0"), 0.1 * np.asarray(ratio).reshape(-1, 1, 1))
        ds[f"{name}_stderr"] = (("kappa", "mach", "eta0"), np.full((4, 1, 1), 0.1 * 0.005))
    good = {"eta_total_plateau": 1, "stationary": 1, "energy_balance_ok": 1, "run_failed": 0}
    for name, value in good.items():
        values = flags.get(name, [value] * 4)
        ds[name] = (("kappa", "mach", "eta0"), np.array(values, np.int8).reshape(-1, 1, 1))
    return ds


FALLING, FLAT = [0.2, 0.12, 0.08, 0.05], [0.98, 0.98, 0.99, 0.99]


def test_resolution_findings_follow_the_study():
    """eta_pot/eta0 falling 0.2 -> 0.05 with kappa (errors 0.005) and eta_diss flat
    agree with the paper; a flat eta_pot, or eta_diss moving by 10%, disagree."""
    good = resolution_findings(_resolution(FALLING, FLAT))
    assert [f.verdict.startswith("agrees") for f in good] == [True, True], good
    bad = resolution_findings(_resolution([0.12, 0.12, 0.125, 0.12], [0.9, 0.95, 0.98, 1.0]))
    assert [f.verdict.startswith("disagrees") for f in bad] == [True, True], bad


@pytest.mark.parametrize("flag, values, words", [
    ("eta_total_plateau", [0, 1, 1, 1], "kappa = 2.5: no blocking plateau"),
    ("stationary", [1, 1, 0, 1], "kappa = 4: drifts"),
    ("energy_balance_ok", [1, 0, 1, 1], "kappa = 3: energy balance broken"),
    ("run_failed", [1, 1, 1, 0], "kappa = 2.5: blew up; kappa = 3: blew up; kappa = 4: blew up"),
])
def test_a_run_that_cannot_be_trusted_makes_the_resolution_findings_undecided(flag, values, words):
    """The same study that agrees, with one run flagged: both of its findings are
    undecided and name the kappa and the reason."""
    for finding in resolution_findings(_resolution(FALLING, FLAT, **{flag: values})):
        assert finding.verdict.startswith("undecided") and words in finding.verdict, finding
