"""The paper's findings on synthetic summaries: each one passes on data built to match
the paper and fails on data built to contradict it; a missing point gives "not in
this grid" and an untrustworthy one "undecided"."""

import numpy as np
import pytest
import xarray as xr

from sph.analysis.findings import findings_html, paper_findings

ETA0 = np.array([1e-5, 1e-4, 2e-4, 1e-3, 1e-2, 0.1, 1.0])
#: ratios to eta0 shaped like the paper's Fig. 1 (rows: Ma 0.1, Ma 3)
PAPER = {
    "eta_kin": [[50, 0.05, 0.02, 1e-3, 1e-4, 1e-4, 1e-4], [1e6, 4000, 0.8, 0.5, 1e-4, 1e-4, 1e-4]],
    "eta_pot": [[30, 8, 5, 0.9, 0.15, 0.12, 0.1], [60, 3, 1.2, 0.5, 0.2, 0.1, 0.08]],
    "eta_diss": [[1.0] * 7, [1.0] * 7],
}
RHO = [[1.004] * 7, [1.15, 1.14, 1.005, 1.004, 1.004, 1.004, 1.004]]
KURTOSIS = [[3.0] * 7, [20, 15, 3.0, 3.0, 3.0, 3.0, 3.0]]


def summary(changes=None, flags=None, eta0=ETA0, replica_spread=1.0) -> xr.Dataset:
    """A summary with the paper's shape; ``changes`` replaces variables (ratios for the
    viscosities), ``flags`` sets per-point flags. Ma 3, eta0 = 1e-4 and 1 have 3 replicas
    whose spread is ``replica_spread`` times the blocking error (0: no replicas)."""
    values = {**PAPER, "rho_mean": RHO, "accel_kurtosis": KURTOSIS,
              "velocity_kurtosis": [[3.0] * 7, [3.05] * 7], **(changes or {})}
    keep = np.isin(ETA0, eta0)
    ds = xr.Dataset(coords={"mach": [0.1, 3.0], "eta0": ETA0[keep]}, attrs={"rho0": 1.0})
    for name, value in values.items():
        value = np.asarray(value, dtype=float)[:, keep]
        scale = ds["eta0"].values if name.startswith("eta") else 1.0
        ds[name] = (("mach", "eta0"), value * scale)
        error = {"rho_mean": 1e-4, "accel_kurtosis": 0.05, "velocity_kurtosis": 0.05}
        ds[f"{name}_stderr"] = (("mach", "eta0"), np.full(value.shape, error.get(name, 1e-3))
                                * scale)
    for name, good in (("failed", 0), ("timestep_ok", 1), ("stationary", 1),
                       ("eta_total_plateau", 1), ("energy_balance_ok", 1)):
        ds[name] = (("mach", "eta0"), np.full((2, keep.sum()), good, np.int8))
    count = np.ones((2, keep.sum()), np.int64)
    for e in (1e-4, 1.0):
        if replica_spread and e in ds["eta0"].values:
            count[1, list(ds["eta0"].values).index(e)] = 3
    ds["replica_count"] = (("mach", "eta0"), count)
    for name in ("eta_kin", "eta_pot", "eta_diss", "eta_total"):
        if name not in ds:
            ds[name] = ds["eta_kin"] + ds["eta_pot"] + ds["eta_diss"]
            ds[f"{name}_stderr"] = ds["eta_kin_stderr"]
        ds[f"{name}_run_stderr"] = ds[f"{name}_stderr"].where(ds["replica_count"] >= 2)
        ds[f"{name}_replica_sd"] = replica_spread * ds[f"{name}_run_stderr"]
    for (name, mach, e), value in (flags or {}).items():
        ds[name].loc[{"mach": mach, "eta0": e}] = value
    return ds


def verdicts(ds) -> dict[str, str]:
    return {f.claim: f.verdict for f in paper_findings(ds)}


def test_the_paper_shaped_summary_agrees_everywhere():
    found = paper_findings(summary())
    assert all(f.verdict.startswith("agrees") for f in found), [
        (f.claim, f.ours, f.verdict) for f in found if not f.verdict.startswith("agrees")]
    assert len(found) == 20
    table = findings_html(found, "Findings")
    assert table.count("<tr>") == len(found) + 1 and "disagrees" not in table


def rows(mach, **values):
    """Ratios with row ``mach`` (0 for Ma 0.1, 1 for Ma 3) replaced."""
    out = {}
    for name, row in values.items():
        base = [list(r) for r in {**PAPER, "rho_mean": RHO, "accel_kurtosis": KURTOSIS,
                                  "velocity_kurtosis": [[3.0] * 7, [3.05] * 7]}[name]]
        base[mach] = row
        out[name] = base
    return out


@pytest.mark.parametrize("claim, changes", [
    ("Ma 3: eta_diss = eta0 over the whole range", rows(1, eta_diss=[1, 1, 1, 1, 0.95, 0.87, 0.75])),
    ("Ma 0.1: |eta_kin| < 0.1% of eta0 for eta0 in [1e-2, 1]",
     rows(0, eta_kin=[50, 0.05, 0.02, 1e-3, 1e-2, 1e-4, 1e-4])),
    ("Ma 0.1: eta_pot about 10% of eta0 for eta0 in [1e-2, 1]",
     rows(0, eta_pot=[30, 8, 5, 0.9, 0.4, 0.3, 0.3])),
    ("Ma 0.1: |eta_pot|/eta0 crosses 1 at eta0 near 0.001",
     rows(0, eta_pot=[30, 8, 5, 3, 2, 0.12, 0.1])),
    ("Ma 3: |eta_pot|/eta0 crosses 1 at eta0 near 0.0002",
     rows(1, eta_pot=[0.5, 0.3, 0.2, 0.1, 0.1, 0.1, 0.08])),
    ("Ma 3: eta_kin more than 1000 eta0 at eta0 = 1e-4",
     rows(1, eta_kin=[1e6, 400, 0.8, 0.5, 1e-4, 1e-4, 1e-4])),
    ("Ma 0.1: eta_kin dominates at the smallest eta0",
     rows(0, eta_kin=[5, 0.05, 0.02, 1e-3, 1e-4, 1e-4, 1e-4])),
    ("Ma 3: a transition in <rho> at small eta0",  # a smooth drift is no transition
     rows(1, rho_mean=[1.15, 1.12, 1.09, 1.06, 1.03, 1.01, 1.004])),
    ("Ma 0.1: no transition in <rho>", rows(0, rho_mean=[1.02, 1.004, 1.004, 1.004, 1.004,
                                                         1.004, 1.004])),
    ("Ma 3: the kinetic regime (eta_kin > eta0) sets in near eta0 = 1e-4",
     rows(1, eta_kin=[1e6, 4000, 50, 20, 5, 1e-4, 1e-4])),
    ("Ma 0.1: no stretched tails in the PDF of a_x (kurtosis 3)",
     rows(0, accel_kurtosis=[3.0, 3.0, 3.0, 3.0, 7.1, 3.0, 3.0])),
    ("Ma 3: stretched tails in the PDF of a_x (kurtosis > 3) exactly where eta_kin > eta0",
     rows(1, accel_kurtosis=[20, 3.0, 3.0, 3.0, 3.0, 3.0, 3.0])),
    ("Ma 3: the velocity PDF is Gaussian", rows(1, velocity_kurtosis=[4.5, 3, 3, 3, 3, 3, 3])),
    ("beyond the paper, Ma 3: eta_diss = eta0 (rho0 / <rho>)^2 where eta_kin < eta0",
     rows(1, eta_diss=[1, 1, 1, 1, 0.95, 0.87, 0.75])),
])
def test_each_finding_fails_on_data_that_contradict_it(claim, changes):
    assert verdicts(summary())[claim].startswith("agrees")
    found = verdicts(summary(changes))
    assert found[claim].startswith("disagrees"), found[claim]


def test_a_denser_fluid_has_a_smaller_eta_diss_by_the_square_of_its_density():
    """eta_diss/eta0 falling to 0.75 where <rho> rises to 1.155 (as at Ma 3, large eta0)
    contradicts the paper's eta_diss = eta0 but agrees with the model's (rho0/<rho>)^2."""
    rho = [1.15, 1.14, 1.005, 1.004, 1.027, 1.072, 1.155]
    found = verdicts(summary({**rows(1, eta_diss=[1, 1, 1, 1, 0.95, 0.87, 0.75]),
                              **rows(1, rho_mean=rho)}))
    assert found["Ma 3: eta_diss = eta0 over the whole range"].startswith("disagrees")
    assert found["beyond the paper, Ma 3: eta_diss = eta0 (rho0 / <rho>)^2 where "
                 "eta_kin < eta0"].startswith("agrees")


REPLICAS = "beyond the paper: the blocking errors match the spread of independent replicas"


def test_replica_spread_checks_the_error_bars():
    """3 replicas whose spread equals the blocking error agree; 10 times it (errors 10 times
    too small) disagrees (the 99.9% interval of the sd of 3 is 0.02-2.76 times the error);
    without replicas the row says so; a drifting replica point makes it undecided."""
    assert verdicts(summary())[REPLICAS] == "agrees"
    assert verdicts(summary(replica_spread=10.0))[REPLICAS] == "disagrees"
    assert verdicts(summary(replica_spread=0.0))[REPLICAS] == "not in this grid"
    drifting = verdicts(summary(flags={("stationary", 3.0, 1.0): 0}))[REPLICAS]
    assert drifting.startswith("undecided") and "eta0 = 1: drifts" in drifting


def test_a_missing_point_is_said_not_hidden():
    """Without eta0 = 1e-4 the claim about it keeps its row, "not in this grid"."""
    found = verdicts(summary(eta0=ETA0[ETA0 != 1e-4]))
    assert found["Ma 3: eta_kin more than 1000 eta0 at eta0 = 1e-4"] == "not in this grid"
    assert len(found) == 20


@pytest.mark.parametrize("flag, bad, word", [
    ("failed", 1, "blew up"), ("timestep_ok", 0, "time-step check"), ("stationary", 0, "drifts"),
    ("eta_total_plateau", 0, "no blocking plateau"), ("energy_balance_ok", 0, "energy balance"),
])
def test_an_untrustworthy_point_makes_its_findings_undecided(flag, bad, word):
    """A flag at Ma 3, eta0 = 1e-4 makes every Ma 3 claim that uses that point undecided,
    naming why; Ma 0.1 claims and Ma 3 claims that do not use it are still decided."""
    found = verdicts(summary(flags={(flag, 3.0, 1e-4): bad}))
    assert found["Ma 3: eta_kin more than 1000 eta0 at eta0 = 1e-4"].startswith("undecided")
    assert word in found["Ma 3: eta_kin more than 1000 eta0 at eta0 = 1e-4"]
    assert found["Ma 3: |eta_kin| < 0.1% of eta0 for eta0 in [1e-2, 1]"].startswith("agrees")
    assert found["Ma 0.1: eta_diss = eta0 over the whole range"].startswith("agrees")


def test_a_missing_kurtosis_is_not_gaussian():
    """NaN kurtosis (too few samples) gives "undecided", never "Gaussian"."""
    kurt = [list(r) for r in KURTOSIS]
    kurt[0][3] = np.nan
    found = verdicts(summary({"accel_kurtosis": kurt}))
    assert found["Ma 0.1: no stretched tails in the PDF of a_x (kurtosis 3)"].startswith("undecided")
