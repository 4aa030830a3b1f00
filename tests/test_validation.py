"""Independent checks of the viscosity: shear-wave decay, and the resolution findings
(the paper's other findings: tests/test_findings.py)."""

import numpy as np
import pytest
import xarray as xr

import sph
from sph.analysis.statistics import fit_decay
from sph.analysis.findings import study_findings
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
    rate gives eta_eff = rho0 rate / k^2 between 0.9 and 1.35 eta0, that is within
    -20% and +25% of eta0 + eta_pot (about 1.1 eta0), the viscosity the stress tensor
    measures at large eta0: the wave feels the implicit part too. Tolerance: finite
    amplitude, finite N and the density excess of the self term."""
    params = sph.Params(n_side=24, mach=0.1, eta0=0.2)
    state = sph.relax(params, progress=False)
    wave = shear_wave(state, params, decay_times=1.5, progress=False)
    k = wave.attrs["wave_number"]
    fit = fit_decay(wave.time.values, wave.amplitude_sin.values,
                    noise=float(np.std(wave.amplitude_cos.values)))
    assert fit.valid, fit.reason
    eta_eff = params.rho0 * fit.rate / k**2
    assert 0.9 * params.eta0 < eta_eff < 1.35 * params.eta0


def _study(pot, diss, kin=(1e-4,) * 4, over="kappa", values=(2.5, 3.0, 4.0, 5.0),
           timestep=True, **flags):
    """A study over ``over`` (4 values) at Ma 0.1, eta0 = 0.1 with errors 0.005 eta0 (1e-5
    eta0 for eta_kin), every run passing its gates (with a time-step check unless not
    ``timestep``); ``flags`` (name: values over it) replace the good ones."""
    from sph.campaign.timestep_check import CHECKED
    from sph.data.contract import BLOCKED, DRIFTING
    ds = xr.Dataset(coords={over: np.array(values), "mach": [0.1], "eta0": [0.1]})
    dims = (over, "mach", "eta0")
    for name, ratio, error in (("eta_pot", pot, 0.005), ("eta_diss", diss, 0.005),
                               ("eta_kin", kin, 1e-5)):
        ds[name] = (dims, 0.1 * np.asarray(ratio).reshape(-1, 1, 1))
        ds[f"{name}_stderr"] = (dims, np.full((4, 1, 1), 0.1 * error))
    good = {"energy_balance_ok": 1, "run_failed": 0, "stationary": 1,
            **{f"{q}_stationary": 1 for q in DRIFTING}, **{f"{q}_plateau": 1 for q in BLOCKED}}
    for name, value in good.items():
        values = flags.get(name, [value] * 4)
        ds[name] = (dims, np.array(values, np.int8).reshape(-1, 1, 1))
    if timestep:
        ds["timestep_verdict"] = (("component", *dims), np.ones((len(CHECKED), 4, 1, 1), np.int8))
        ds = ds.assign_coords(component=list(CHECKED))
    return ds


FALLING, FLAT = [0.2, 0.12, 0.08, 0.05], [0.98, 0.98, 0.99, 0.99]


def test_resolution_findings_follow_the_study():
    """eta_pot/eta0 falling 0.2 -> 0.05 with kappa (errors 0.005), eta_diss flat and
    eta_kin at 1e-4 eta0 agree with the paper; a flat eta_pot, eta_diss moving by 10% and
    eta_kin reaching 0.5% of eta0 disagree."""
    good = study_findings(_study(FALLING, FLAT), "kappa")
    assert [f.verdict.startswith("agrees") for f in good] == [True, True, True], good
    bad = study_findings(_study([0.12, 0.12, 0.125, 0.12], [0.9, 0.95, 0.98, 1.0],
                                kin=[1e-4, 1e-4, 5e-3, 1e-4]), "kappa")
    assert [f.verdict.startswith("disagrees") for f in bad] == [True, True, True], bad


def test_size_findings_follow_the_study():
    """Over n_side 16 ... 64: eta_diss flat and eta_kin small agree (eta_pot makes no
    claim over N); eta_diss falling by 10% with N, or eta_kin at 0.3% of eta0 at
    n_side = 16, disagree. A study over anything else is refused, the scheme study's too
    (the paper says nothing of other schemes)."""
    sizes = {"over": "n_side", "values": (16, 24, 32, 64)}
    good = study_findings(_study(FLAT, FLAT, **sizes), "n_side")
    assert len(good) == 2 and all(f.verdict.startswith("agrees") for f in good), good
    assert "n_side" in good[0].claim
    bad = study_findings(_study(FLAT, [1.0, 0.97, 0.94, 0.9], kin=[3e-3, 1e-4, 1e-4, 1e-4],
                                **sizes), "n_side")
    assert all(f.verdict.startswith("disagrees") for f in bad), bad
    for other in ("gamma", "scheme"):
        with pytest.raises(ValueError, match="kappa, n_side"):
            study_findings(_study(FLAT, FLAT), other)


SCHEMES = ("cubic/espanol-revenga/summation", "lucy/espanol-revenga/summation",
           "lucy/morris/summation", "lucy/espanol-revenga/continuity")


@pytest.mark.parametrize("over, label", [("kappa", r"$\kappa = h / \Delta x$"),
                                         ("n_side", r"$N = n_{\rm side}^2$"),
                                         ("scheme", "SPH scheme (kernel/viscous force)")])
def test_a_study_figure_is_drawn_against_what_the_study_varies(over, label):
    """The figure of a study has its variable on the x axis of both panels (against N,
    n_side^2; the schemes at 0, 1, 2, ..., ticked with their names), and one line per
    (Mach, eta0) in the legend."""
    from sph.campaign.figures import fig_study, plt
    values = {"kappa": (2.5, 3.0, 4.0, 5.0), "n_side": (16, 24, 32, 64), "scheme": SCHEMES}[over]
    fig = fig_study(_study(FALLING, FLAT, over=over, values=values), over)
    for ax in fig.axes:
        assert ax.get_xlabel() == label
    x = fig.axes[0].lines[0].get_xdata()
    expected = (np.arange(4) if over == "scheme" else np.square(values) if over == "n_side"
                else values)
    np.testing.assert_allclose(x, expected)
    if over == "scheme":
        assert [t.get_text() for t in fig.axes[0].get_xticklabels()] == list(SCHEMES)
    assert "Ma = 0.1" in fig.axes[0].get_legend().get_texts()[0].get_text()
    plt.close(fig)


@pytest.mark.parametrize("flag, values, words", [
    ("eta_diss_plateau", [0, 1, 1, 1], "kappa = 2.5: no blocking plateau for eta_diss"),
    ("eta_diss_stationary", [1, 1, -1, 1], "kappa = 4: eta_diss drifts"),
    ("energy_balance_ok", [1, 0, 1, 1], "kappa = 3: energy balance undecided"),
    ("run_failed", [1, 1, 1, 0], "kappa = 2.5: blew up; kappa = 3: blew up; kappa = 4: blew up"),
])
def test_a_run_that_cannot_be_trusted_makes_the_resolution_findings_undecided(flag, values, words):
    """The same study that agrees, with one run flagged: the finding on eta_diss is
    undecided and names the kappa and the reason."""
    found = study_findings(_study(FALLING, FLAT, **{flag: values}), "kappa")
    diss = next(f for f in found if "eta_diss independent" in f.claim)
    assert diss.verdict.startswith("undecided") and words in diss.verdict, diss
    assert diss.decide


def test_a_study_without_a_timestep_check_is_undecided():
    """Study runs with no run at dt/2 cannot carry a verdict: every row says so, and that
    a repeat at dt/2 would decide it."""
    for finding in study_findings(_study(FALLING, FLAT, timestep=False), "kappa"):
        assert finding.verdict.startswith("undecided") and "no time-step check" in finding.verdict
        assert "a repeat at dt/2" in finding.decide


def test_a_large_error_bar_leaves_a_study_finding_undecided():
    """eta_diss spread 0.04 eta0 with errors of 0.02 eta0 straddles the 5% band: undecided,
    with how much longer the runs would need to be."""
    study = _study(FALLING, [0.98, 1.0, 1.02, 0.99])
    study["eta_diss_stderr"][:] = 0.1 * 0.02
    diss = next(f for f in study_findings(study, "kappa") if "eta_diss independent" in f.claim)
    assert diss.verdict == "undecided" and "longer" in diss.decide, diss


def test_a_study_not_run_says_how_to_run_it():
    """Without a study's summary its rows stay, "not in this grid", naming make studies
    and the config that runs it."""
    from sph.analysis.findings import absent_study
    for over, config, count in (("kappa", "config/kappa.yaml", 3), ("n_side", "config/size.yaml", 2)):
        rows = absent_study(over)
        assert len(rows) == count
        assert all(r.verdict == "not in this grid" and "make studies" in r.ours
                   and config in r.ours for r in rows)
