"""The paper's findings on synthetic summaries: every claim has its four cases. On a summary
shaped like the paper's Fig. 1-4 with honest small errors it agrees; changed to contradict
it, it disagrees; with an error bar large enough to straddle its band's edge, it is
undecided and says what would decide it; without the points it needs, it is "not in this
grid". The audit's examples (issue: verdicts as equivalence tests) are regression tests."""

import math

import numpy as np
import pytest

from sph.errors import FileContractError
import xarray as xr

from sph.analysis import statistics
from sph.analysis.findings import (CLAIMS, findings_html, findings_markdown, paper_findings,
                                  replica_finding)
from sph.data.contract import BLOCKED, DRIFTING
from sph.campaign.timestep_check import CHECKED

ETA0 = np.array([1e-5, 3e-5, 1e-4, 2e-4, 3e-4, 1e-3, 3e-3, 1e-2, 0.1, 1.0])
MACHS = (0.1, 3.0)
#: values shaped like the paper's (rows: Ma 0.1, Ma 3); viscosities as ratios to eta0
PAPER = {
    "eta_kin": [[50, 10, 0.05, 0.03, 0.02, 1e-3, 5e-4, 1e-4, 1e-4, 1e-4],
                [1e6, 1e5, 4000, 0.8, 0.6, 0.5, 0.1, 1e-4, 1e-4, 1e-4]],
    "eta_pot": [[30, 20, 8, 5, 3, 1.5, 0.5, 0.15, 0.12, 0.1],
                [60, 20, 3, 0.5, 0.4, 0.3, 0.2, 0.12, 0.1, 0.08]],
    "eta_diss": [[1.0] * 10, [1.0] * 10],
    "rho_mean": [[1.004] * 10, [1.15, 1.15, 1.15, 1.005, 1.005, 1.004, 1.004, 1.004, 1.004,
                                1.004]],
    "accel_kurtosis": [[3.0] * 10, [40, 25, 15, 3.0, 3.0, 3.0, 3.0, 3.0, 3.0, 3.0]],
    "velocity_kurtosis": [[3.0] * 10, [3.05] * 10],
    "accel_largest": [[1.0] * 10, [80, 60, 40, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0]],
    "accel_rho_correlation": [[0.1] * 10, [0.6] * 10],
    "accel_vorticity_correlation": [[0.0] * 10, [0.05] * 10],
}
#: errors: relative to eta0 for the viscosities, absolute otherwise
ERRORS = {"eta_kin": 1e-5, "eta_pot": 1e-3, "eta_diss": 1e-3, "rho_mean": 1e-4,
          "accel_kurtosis": 0.05, "velocity_kurtosis": 0.02, "accel_largest": 0.01,
          "accel_rho_correlation": 0.02, "accel_vorticity_correlation": 0.02}
BINS = np.linspace(-10, 10, 82)
CENTERS = 0.5 * (BINS[1:] + BINS[:-1])


def _paper_curve():
    variance = statistics.stretched_moments(statistics.PAPER_BETA, statistics.PAPER_G)[0]
    return statistics.stretched_exponential(CENTERS, statistics.PAPER_BETA, statistics.PAPER_G,
                                            sigma=1 / math.sqrt(variance))


def summary(eta0=ETA0, machs=MACHS, replicas=30) -> xr.Dataset:
    """A summary of the paper's shape, every gate passing; ``replicas`` at three points of
    Ma 3 (whose spread matches the blocking errors exactly)."""
    keep = np.isin(ETA0, eta0)
    rows = [MACHS.index(m) for m in machs]
    ds = xr.Dataset(coords={"mach": list(machs), "eta0": ETA0[keep], "a_bin": CENTERS,
                            "component": list(CHECKED)},
                    attrs={"rho0": 1.0, "shear_rate": 1.0, "box_length": 1.0})
    dims = ("mach", "eta0")
    e = ds["eta0"].values
    for name, value in PAPER.items():
        value = np.asarray(value, float)[rows][:, keep]
        scale = e if name.startswith("eta") else 1.0
        ds[name] = (dims, value * scale)
        ds[f"{name}_stderr"] = (dims, np.full(value.shape, ERRORS[name]) * scale)
    ds["eta_total"] = ds["eta_kin"] + ds["eta_pot"] + ds["eta_diss"]
    ds["eta_total_stderr"] = np.sqrt(ds["eta_kin_stderr"] ** 2 + ds["eta_pot_stderr"] ** 2)
    for q in DRIFTING:
        ds[f"{q}_drift"] = xr.zeros_like(ds[q])
        ds[f"{q}_drift_stderr"] = 2 * ds[f"{q}_stderr"]
        ds[f"{q}_stationary"] = (dims, np.ones(ds[q].shape, np.int8))
    for q in BLOCKED:
        ds[f"{q}_plateau"] = (dims, np.ones(ds["eta_kin"].shape, np.int8))
    for name, good in (("failed", 0), ("timestep_ok", 1), ("stationary", 1),
                       ("energy_balance_ok", 1), ("dt_within_run_limits", 1)):
        ds[name] = (dims, np.full(ds["eta_kin"].shape, good, np.int8))
    ds["timestep_verdict"] = (("component", *dims), np.ones((len(CHECKED), *ds["eta_kin"].shape),
                                                            np.int8))
    heating = np.where((np.array(machs)[:, None] == 0.1) & (e[None, :] <= 3e-5), 0.1, 0.0)
    ds["kinetic_energy_rate"] = heating * ds["eta_total"]
    ds["kinetic_energy_rate_stderr"] = 1e-3 * ds["eta_total"]
    gauss = np.exp(-CENTERS**2 / 2) / math.sqrt(2 * math.pi)
    pdf = np.broadcast_to(gauss, (*ds["eta_kin"].shape, CENTERS.size)).copy()
    if 3.0 in machs and 1e-5 in e:
        pdf[list(machs).index(3.0), list(e).index(1e-5)] = _paper_curve()
    ds["accel_pdf"] = ((*dims, "a_bin"), pdf)
    ds["accel_pdf_stderr"] = ((*dims, "a_bin"), 1e-3 * pdf + 1e-9)
    count = np.ones(ds["eta_kin"].shape, np.int64)
    if 3.0 in machs:
        for value in (1e-4, 2e-4, 1.0):
            if value in e:
                count[list(machs).index(3.0), list(e).index(value)] = replicas
    ds["replica_count"] = (dims, count)
    for name in ("eta_kin", "eta_pot", "eta_diss", "eta_total"):
        ds[f"{name}_run_stderr"] = ds[f"{name}_stderr"].where(ds["replica_count"] >= 2)
        ds[f"{name}_replica_sd"] = ds[f"{name}_run_stderr"].copy()
    return ds


def put(ds, name, mach, eta0, value, error=None):
    """Set ``name`` at (mach, eta0): a ratio to eta0 for a viscosity; and its error."""
    scale = eta0 if name.startswith("eta") else 1.0
    at = {"mach": mach, "eta0": eta0}
    if value is not None:
        ds[name].loc[at] = value * scale
    if error is not None:
        ds[f"{name}_stderr"].loc[at] = error * scale
        if f"{name}_drift_stderr" in ds:
            ds[f"{name}_drift_stderr"].loc[at] = 2 * error * scale
    return ds


def verdicts(ds) -> dict[str, str]:
    return {f.claim: f.verdict for f in paper_findings(ds)}


def find(ds, start: str):
    """The row of the one claim whose text starts with ``start``."""
    claims = [c for c in CLAIMS if c.claim.startswith(start)]
    assert len(claims) == 1, (start, [c.claim for c in claims])
    return claims[0].evaluate(ds)


def test_the_paper_shaped_summary_agrees_everywhere():
    found = paper_findings(summary())
    assert len(found) == len(CLAIMS) + 1
    assert all(f.verdict.startswith("agrees") for f in found), [
        (f.claim, f.ours, f.verdict) for f in found if not f.verdict.startswith("agrees")]
    table = findings_html(found, "Findings", footer="cost")
    assert table.count("<tr>") == len(found) + 1 and "class='bad'" not in table
    assert f"{len(found)} agrees" in table and "cost" in table
    markdown = findings_markdown(found, "Findings", footer="cost").splitlines()
    rows = [line for line in markdown if line.startswith("| ")]
    assert len(rows) == len(found) + 1 and all(r.count(" | ") == 5 for r in rows)
    assert f"{len(found)} agrees" in markdown[2] and markdown[-1] == "cost"


LARGE = ETA0[ETA0 >= 1e-2]


def every(name, mach, eta0, value, error):
    """The same change at every eta0 of ``eta0``: a range claim is decided on the majority
    of its points, so it is undecided only where most of them cannot tell."""
    return [(name, mach, e, value, error) for e in eta0]


# claim (start of its text): a change that contradicts it, one whose error bar straddles
# its band's edge, and the grid without a point it needs (eta0 kept, Machs kept)
K01, K3 = 0, 1
CASES = {
    "Ma 0.1: eta_diss = eta0": (
        [("eta_diss", 0.1, 1e-3, 0.9, None)], every("eta_diss", 0.1, ETA0, 1.04, 0.01),
        (ETA0, (3.0,))),
    "Ma 3: eta_diss = eta0": (
        [("eta_diss", 3.0, 1.0, 0.75, None)], every("eta_diss", 3.0, ETA0, 0.96, 0.01),
        (ETA0, (0.1,))),
    "Ma 0.1: |eta_kin| < 0.1%": (
        [("eta_kin", 0.1, 0.1, 0.01, None)],
        every("eta_kin", 0.1, LARGE, 0.01, 0.006),  # the audit's 0.01 +- 0.006
        (ETA0[ETA0 < 1e-2], MACHS)),
    "Ma 3: |eta_kin| < 0.1%": (
        [("eta_kin", 3.0, 1.0, -0.005, None)], every("eta_kin", 3.0, LARGE, 0.0, 0.001),
        (ETA0[ETA0 < 1e-2], MACHS)),
    "Ma 0.1: eta_pot about 10%": (
        [("eta_pot", 0.1, 0.1, 0.4, None)], every("eta_pot", 0.1, LARGE, 0.2, 0.02),
        (ETA0, (3.0,))),
    "Ma 3: eta_pot not negligible": (
        [("eta_pot", 3.0, 1.0, 0.001, None)], every("eta_pot", 3.0, LARGE, 0.01, 0.005),
        (ETA0[ETA0 < 1e-2], MACHS)),
    "eta_pot smaller at Ma 3": (
        [("eta_pot", 3.0, 0.1, 0.2, None)], every("eta_pot", 3.0, LARGE, None, 0.05),
        (ETA0, (0.1,))),
    "Ma 0.1: |eta_pot|/eta0 falls through 1": (
        [("eta_pot", 0.1, 1e-3, 0.5, None), ("eta_pot", 0.1, 3e-4, 0.5, None),
         ("eta_pot", 0.1, 2e-4, 0.5, None), ("eta_pot", 0.1, 1e-4, 0.5, None)],
        [("eta_pot", 0.1, 3e-3, 0.5, 1.0)], (ETA0[:1], MACHS)),
    "Ma 3: |eta_pot|/eta0 falls through 1": (
        [("eta_pot", 3.0, 1e-4, 0.5, None), ("eta_pot", 3.0, 3e-5, 0.5, None)],
        [("eta_pot", 3.0, 1e-4, 3.0, 5.0), ("eta_pot", 3.0, 2e-4, 0.5, 2.0),
         ("eta_pot", 3.0, 3e-4, 0.4, 2.0), ("eta_pot", 3.0, 1e-3, 0.3, 2.0)],
        (ETA0, (0.1,))),
    "Ma 3: eta_kin more than 1000 eta0": (
        [("eta_kin", 3.0, 1e-4, 400, None)], [("eta_kin", 3.0, 1e-4, 1100, 200)],
        (ETA0[ETA0 != 1e-4], MACHS)),
    "Ma 0.1: eta_kin dominates": (
        [("eta_kin", 0.1, 1e-5, 5, None)], [("eta_kin", 0.1, 1e-5, 31, 2)],
        (ETA0[1:], MACHS)),
    "Ma 3: eta_kin dominates": (
        [("eta_kin", 3.0, 1e-5, 20, None)], [("eta_kin", 3.0, 1e-5, 65, 10)],
        (ETA0[1:], MACHS)),
    "the kinetic dominance is more pronounced": (
        [("eta_kin", 0.1, 1e-4, 5000, None)], [("eta_kin", 3.0, 1e-4, 4000, 10000)],
        (ETA0, (3.0,))),
    "Ma 3: the kinetic regime": (
        [("eta_kin", 3.0, 2e-4, 20, None)],  # the audit: 2e-4 on the kinetic side
        [("eta_kin", 3.0, 1e-4, 4000, 5000)], (ETA0[ETA0 != 2e-4], MACHS)),
    "Ma 3: <rho> jumps": (
        [("rho_mean", 3.0, 1e-4, 1.01, None), ("rho_mean", 3.0, 3e-5, 1.01, None),
         ("rho_mean", 3.0, 1e-5, 1.01, None)],
        [("rho_mean", 3.0, 1e-4, 1.06, 0.01)], (ETA0[ETA0 != 1e-4], MACHS)),
    "Ma 0.1: no transition in <rho>": (
        [("rho_mean", 0.1, 1e-3, 1.1, None)], every("rho_mean", 0.1, ETA0, None, 0.03),
        (ETA0[:1], MACHS)),
    "Ma 3: stretched tails": (
        [("accel_kurtosis", 3.0, 1e-2, 7.0, None)],
        every("accel_kurtosis", 3.0, ETA0, None, 100.0), (ETA0, (0.1,))),
    "Ma 0.1: no stretched tails": (
        [("accel_kurtosis", 0.1, 1e-2, 7.1, None)],
        every("accel_kurtosis", 0.1, ETA0, 8.0, 3.0),  # the audit's 8 +- 3
        (ETA0, (3.0,))),
    "Ma 3: the kurtosis of a_x rises": (
        [("accel_kurtosis", 3.0, 1e-5, 10.0, None)],
        [("accel_kurtosis", 3.0, 1e-5, 30.0, 10.0)], (ETA0[ETA0 > 1e-4], MACHS)),
    "Ma 3: the tail of the a_x PDF": ("tail", "tail", (ETA0[1:], MACHS)),
    "Ma 3: the largest |a_x|": (
        [("accel_largest", 3.0, 1e-4, 5.0, None)], [("accel_largest", 3.0, 1e-4, 14.0, 2.0)],
        (ETA0[ETA0 != 2e-4], MACHS)),
    "Ma 3, eta0 = 1e-4: |a| goes with the density": (
        [("accel_rho_correlation", 3.0, 1e-4, 0.1, None)],
        [("accel_rho_correlation", 3.0, 1e-4, 0.35, 0.1)], (ETA0[ETA0 != 1e-4], MACHS)),
    "Ma 3, eta0 = 1e-4: |a| does not go with the vorticity": (
        [("accel_vorticity_correlation", 3.0, 1e-4, 0.5, None)],
        [("accel_vorticity_correlation", 3.0, 1e-4, 0.25, 0.1)], (ETA0[ETA0 != 1e-4], MACHS)),
    "Ma 0.1: the velocity PDF is Gaussian": (
        [("velocity_kurtosis", 0.1, 1e-5, 5.0, None)],
        [("velocity_kurtosis", 0.1, 1e-5, 5.0, 1.0),  # the audit's 5 +- 1
         ("velocity_kurtosis", 0.1, 3e-5, 5.0, 1.0)], (ETA0[ETA0 > 3e-5], MACHS)),
    "Ma 3: the velocity PDF is Gaussian": (
        [("velocity_kurtosis", 3.0, 1e-4, 2.3, None)],
        [("velocity_kurtosis", 3.0, 1e-5, 3.3, 0.2), ("velocity_kurtosis", 3.0, 3e-5, 3.3, 0.2),
         ("velocity_kurtosis", 3.0, 1e-4, 3.3, 0.2)], (ETA0[ETA0 > 1e-4], MACHS)),
    "beyond the paper, Ma 0.1: the velocity PDF outside": (
        [("velocity_kurtosis", 0.1, 1e-2, 2.31, None)],
        every("velocity_kurtosis", 0.1, ETA0, 2.7, 0.2), (ETA0[ETA0 < 1e-4], MACHS)),
    "beyond the paper, Ma 3: the velocity PDF outside": (
        [("velocity_kurtosis", 3.0, 1.0, 6.0, None)],
        every("velocity_kurtosis", 3.0, ETA0, 3.3, 0.3), (ETA0[ETA0 <= 1e-4], MACHS)),
    "beyond the paper, Ma 0.1: eta_diss = eta0 (rho0": (
        [("eta_diss", 0.1, 0.1, 0.9, None)], every("eta_diss", 0.1, ETA0, 0.96, 0.02),
        (ETA0[ETA0 < 3e-5], MACHS)),
    "beyond the paper, Ma 3: eta_diss = eta0 (rho0": (
        [("eta_diss", 3.0, 1.0, 0.75, None)], every("eta_diss", 3.0, ETA0, 0.96, 0.02),
        (ETA0[ETA0 <= 1e-4], MACHS)),
    "beyond the paper, Ma 0.1: eta0 <= 3e-5 heats": ("cool", "noisy heat", (ETA0[2:], MACHS)),
}


def _apply(ds, changes):
    if changes == "tail":  # a Gaussian tail: 1e-6 of the paper's mass
        ds["accel_pdf"].loc[{"mach": 3.0, "eta0": 1e-5}] = ds["accel_pdf"].sel(mach=0.1, eta0=1e-5)
        return ds
    if changes == "cool":
        ds["kinetic_energy_rate"][:] = 0.0
        return ds
    if changes == "noisy heat":
        ds["kinetic_energy_rate_stderr"][:] = 0.05 * ds["eta_total"]
        ds["kinetic_energy_rate"] = 0.01 * ds["eta_total"].where(ds["kinetic_energy_rate"] > 0, 0)
        return ds
    for name, mach, eta0, value, error in changes:
        put(ds, name, mach, eta0, value, error)
    return ds


def _tail_undecided():
    """The paper's tail shape with errors of 60% of each bin: straddles a factor 3."""
    ds = summary()
    ds["accel_pdf_stderr"].loc[{"mach": 3.0, "eta0": 1e-5}] = 20 * ds["accel_pdf"].sel(
        mach=3.0, eta0=1e-5)
    return ds


def test_every_claim_has_its_four_cases():
    """Each entry of CLAIMS is in CASES (adding a claim means adding its cases)."""
    starts = [next((k for k in CASES if c.claim.startswith(k)), None) for c in CLAIMS]
    assert None not in starts, [c.claim for c, s in zip(CLAIMS, starts) if s is None]
    assert len(set(starts)) == len(CLAIMS)


@pytest.mark.parametrize("start", list(CASES))
def test_a_claim_agrees_on_the_paper_shaped_summary(start):
    assert find(summary(), start).verdict.startswith("agrees"), find(summary(), start)


@pytest.mark.parametrize("start", list(CASES))
def test_a_claim_disagrees_on_data_that_contradict_it(start):
    found = find(_apply(summary(), CASES[start][0]), start)
    assert found.verdict.startswith("disagrees"), found


@pytest.mark.parametrize("start", list(CASES))
def test_a_large_error_bar_leaves_a_claim_undecided(start):
    ds = _tail_undecided() if CASES[start][1] == "tail" else _apply(summary(), CASES[start][1])
    found = find(ds, start)
    assert found.verdict.startswith("undecided"), found
    assert found.decide, found  # and it says what would decide it


@pytest.mark.parametrize("start", list(CASES))
def test_a_claim_without_its_points_is_not_in_this_grid(start):
    eta0, machs = CASES[start][2]
    found = find(summary(eta0=eta0, machs=machs), start)
    assert found.verdict == "not in this grid", found
    assert found.ours.startswith("needs") or "scope" in found.ours or "fewer" in found.ours


REPLICAS = "beyond the paper: the blocking errors match"


def test_the_replica_row_has_its_four_cases():
    """30 replicas at 3 points whose spread equals the blocking error agree (the pooled
    interval on 87 degrees of freedom is about [0.8, 1.3]); a spread 5 times the errors
    disagrees; with 3 replicas (the audit: 0.02-2.76 let errors 2x too small through) a
    spread equal to the errors straddles 2 and is undecided, naming how many more replica
    runs would decide; without replicas the row says so."""
    assert replica_finding(summary()).verdict == "agrees"
    wide = summary()
    for c in ("eta_kin", "eta_pot", "eta_diss", "eta_total"):
        wide[f"{c}_replica_sd"] *= 5
    assert replica_finding(wide).verdict == "disagrees"
    few = replica_finding(summary(replicas=3))
    assert few.verdict == "undecided" and "more replica runs" in few.decide, few
    assert replica_finding(summary(replicas=1)).verdict == "not in this grid"


def test_errors_twice_too_small_do_not_agree_with_three_replicas():
    """The audit: with 3 replicas, a spread twice the blocking error agreed. Now the
    interval of the ratio reaches beyond the band: undecided at best."""
    ds = summary(replicas=3)
    for c in ("eta_kin", "eta_pot", "eta_diss", "eta_total"):
        ds[f"{c}_replica_sd"] *= 2
    assert replica_finding(ds).verdict != "agrees"


def test_a_range_claim_is_decided_without_an_untrustworthy_extra_point():
    """Ma 0.1, eta0 = 1e-5 heats (eta_diss drifts there, no plateau): the claim over the
    whole range is decided on the other 9 points, naming the one left out and why."""
    ds = summary()
    ds["eta_diss_stationary"].loc[{"mach": 0.1, "eta0": 1e-5}] = -1
    ds["eta_diss_plateau"].loc[{"mach": 0.1, "eta0": 1e-5}] = 0
    found = find(ds, "Ma 0.1: eta_diss = eta0")
    assert found.verdict.startswith("agrees at 9 of 10 eta0"), found
    assert "eta0 = 1e-05 (eta_diss drifts, no blocking plateau for eta_diss)" in found.verdict


def test_a_claim_is_undecided_when_its_defining_point_cannot_be_trusted():
    """eta_kin changes at dt/2 at Ma 3, eta0 = 1e-4: the claim defined there and the onset
    (bracketed by it) are undecided, and a smaller dt would decide; eta_diss at the same
    point is still carried (its own check passes)."""
    ds = summary()
    ds["timestep_verdict"].loc[{"component": "eta_kin", "mach": 3.0, "eta0": 1e-4}] = -1
    found = find(ds, "Ma 3: eta_kin more than 1000 eta0")
    assert found.verdict.startswith("undecided") and "eta_kin changes at dt/2" in found.verdict
    assert "a smaller dt" in found.decide
    onset = find(ds, "Ma 3: the kinetic regime")
    assert onset.verdict.startswith("undecided") and "cannot tell" in onset.verdict, onset
    assert find(ds, "Ma 3: eta_diss = eta0").verdict.startswith("agrees at 10 of 10")


def test_a_missing_flag_never_passes():
    """A summary without the stationarity of eta_diss, or the time-step verdicts, leaves
    the claims reading them undecided, naming what is missing."""
    found = find(summary().drop_vars("eta_diss_stationary"), "Ma 3: eta_diss = eta0")
    assert found.verdict.startswith("undecided") and "no stationarity test" in found.verdict
    found = find(summary().drop_vars("timestep_verdict"), "Ma 3: eta_diss = eta0")
    assert "no time-step check of eta_diss" in found.verdict


def test_the_energy_balance_and_stationarity_flags_missing_never_pass():
    """The audit: a summary without stationary and energy_balance_ok was judged as if both
    passed. Without them, the viscosity rows are undecided, naming what is missing."""
    found = find(summary().drop_vars(["stationary", "energy_balance_ok"]),
                 "Ma 3: eta_diss = eta0")
    assert found.verdict.startswith("undecided") and "no energy-balance flag" in found.verdict, found


def test_a_summary_without_the_errors_the_claims_read_is_refused():
    """The audit: a summary without its standard errors was a traceback. It is refused in
    one line naming what it lacks."""
    ds = summary()
    ds = ds.drop_vars([v for v in ds.data_vars if v.endswith("_stderr")])
    with pytest.raises(FileContractError, match="a summary without .*eta_diss_stderr"):
        paper_findings(ds)


def test_dt_beyond_the_runs_limits_needs_the_timestep_check():
    """Without a time-step check a point whose dt exceeded its own limits says so."""
    ds = summary().drop_vars("timestep_verdict")
    ds["dt_within_run_limits"].loc[{"mach": 3.0, "eta0": 1e-4}] = 0
    found = find(ds, "Ma 3: eta_kin more than 1000 eta0")
    assert "dt beyond the run's own limits" in found.verdict


def test_a_drift_that_crosses_the_band_is_not_carried():
    """eta_diss/eta0 = 1.04 +- 0.002 whose halves are 1.00 and 1.08 (a drift the margin
    cannot rule out at its error): the whole window agrees, the second half disagrees,
    so the point is undecided."""
    ds = put(summary(), "eta_diss", 3.0, 1e-3, 1.04, 0.002)
    ds["eta_diss_drift"].loc[{"mach": 3.0, "eta0": 1e-3}] = 0.08 * 1e-3
    ds["eta_diss_drift_stderr"].loc[{"mach": 3.0, "eta0": 1e-3}] = 0.004 * 1e-3
    found = find(ds, "Ma 3: eta_diss = eta0")
    assert "halves disagree" in found.ours and "undecided at eta0 = 0.001" in found.verdict


@pytest.mark.parametrize("start, changes", [
    # a crossing that rises with eta0 through 1 near 5e-4
    ("Ma 0.1: |eta_pot|/eta0 falls through 1",
     [("eta_pot", 0.1, e, r, None) for e, r in zip(ETA0, (0.1, 0.2, 0.3, 0.5, 0.8, 2, 3, 4, 5, 6))]),
    # the kinetic regime reaching 3e-4
    ("Ma 3: the kinetic regime", [("eta_kin", 3.0, 2e-4, 20, None),
                                  ("eta_kin", 3.0, 3e-4, 20, None)]),
    # a jump in <rho> between 0.3 and 1 is not the transition at small eta0
    ("Ma 3: <rho> jumps", [("rho_mean", 3.0, e, 1.004, None) for e in (1e-5, 3e-5, 1e-4)]
     + [("rho_mean", 3.0, 1.0, 1.15, None)]),
])
def test_the_audits_shape_examples_do_not_agree(start, changes):
    found = find(_apply(summary(), changes), start)
    assert found.verdict.startswith("disagrees"), found


def test_a_dip_below_1_at_the_smallest_eta0_is_not_the_crossing():
    """The audit: a dip of |eta_pot|/eta0 below 1 at 1e-5 was taken as the crossing. The
    crossing is where the ratio last falls through 1, between 1e-4 and 2e-4 here."""
    found = find(put(summary(), "eta_pot", 3.0, 1e-5, 0.5), "Ma 3: |eta_pot|/eta0 falls")
    assert found.verdict.startswith("agrees") and "[0.0001, 0.0002]" in found.verdict, found


def test_the_docs_list_every_claim():
    """docs/findings.md's table has a row for each entry of CLAIMS, in its words."""
    from pathlib import Path
    docs = (Path(__file__).parents[1] / "docs/findings.md").read_text()
    missing = [c.claim for c in CLAIMS if c.claim.replace("|", "\\|") not in docs]
    assert not missing, missing


def test_a_run_without_snapshots_has_no_correlation_row():
    """The correlations come from the snapshots, which only some points record."""
    ds = summary()
    ds["accel_rho_correlation"].loc[{"mach": 3.0, "eta0": 1e-4}] = np.nan
    found = find(ds, "Ma 3, eta0 = 1e-4: |a| goes with the density")
    assert found.verdict == "not in this grid" and "accel_rho_correlation" in found.ours
