"""Which points can carry a verdict on a quantity: the gates of each quantity a claim reads.

A point is kept out of a claim only for a reason that bears on a quantity the claim
reads. For a quantity q at a point (a summary, or a study, selected down to one run):

- the run blew up (``failed``, or ``run_failed`` in a study);
- the time-step check of q (``timestep_verdict``) is not "equivalent": different at the
  smaller dt (a smaller dt would decide), undecided (a longer repeat would), or absent
  (then also saying whether dt exceeded the run's own limits, ``dt_within_run_limits``);
- q drifts beyond its margin over the kept window (``<q>_stationary`` = -1: no steady
  state); a drift that the data cannot decide is weighed by the claim itself, on each
  half of the window (:mod:`sph.analysis.findings`);
- blocking found no plateau for q (``<q>_plateau`` = 0: its error is only a lower bound);
- for a viscosity, the energy balance is not shown (``energy_balance_ok`` != 1).

A flag a gate needs and that the file lacks is a reason too: a missing flag never passes.

The flags of a run that are known bad, as the summary's replica spread and the time-step
check read them too: :func:`blew_up`, :func:`balance_broken`, :func:`drifts`, and
:func:`has_plateau` for the one that must be shown good.
"""

from typing import NamedTuple

import numpy as np
import xarray as xr

from ..data.variables import BLOCKED, DRIFTING, VISCOSITIES
from .verdict import CODE, DISAGREES

#: the gates that stand for a quantity with none of its own: the samples of a_x carry
#: the PDF, the largest |a_x| and the snapshots' correlations
STANDS_FOR = {"accel_pdf": "accel_kurtosis", "accel_largest": "accel_kurtosis",
              "accel_rho_correlation": "accel_kurtosis",
              "accel_vorticity_correlation": "accel_kurtosis"}
#: quantities judged where the flow is not steady (the heating rate): only a blow-up keeps
#: them out
UNSTEADY = ("kinetic_energy_rate",)


class Reason(NamedTuple):
    """Why a point cannot carry a verdict on a quantity, and what would decide it."""

    what: str
    decide: str


def blew_up(runs: xr.Dataset) -> xr.DataArray:
    """Where a run blew up (``run_failed`` of a point file)."""
    return runs["run_failed"] != 0


def balance_broken(runs: xr.Dataset) -> xr.DataArray:
    """Where a run's energy balance is decided broken (``energy_balance_ok`` -1)."""
    return runs["energy_balance_ok"] == CODE[DISAGREES]


def drifts(runs: xr.Dataset, quantity: str) -> xr.DataArray:
    """Where ``quantity`` is decided to drift beyond its margin (``<quantity>_stationary`` -1)."""
    return runs[f"{quantity}_stationary"] == CODE[DISAGREES]


def has_plateau(runs: xr.Dataset, quantity: str) -> xr.DataArray:
    """Where blocking found a plateau for ``quantity`` (``<quantity>_plateau`` 1)."""
    return runs[f"{quantity}_plateau"] == 1


def _flag(point: xr.Dataset, name: str, quantity: str | None = None):
    """The value of flag ``name`` at ``point`` (of component ``quantity`` if it has one),
    None if the point lacks it."""
    if name not in point:
        return None
    value = point[name]
    if "component" in value.dims:
        if quantity not in value["component"].values:
            return None
        value = value.sel(component=quantity)
    return int(np.asarray(value.values).item())


def _timestep_reasons(point: xr.Dataset, q: str) -> list[Reason]:
    """Why the time-step check of ``q`` at ``point`` keeps it out: absent, undecided or
    different at the smaller dt; empty when equivalent."""
    dt = _flag(point, "timestep_verdict", q)
    if dt is None:
        limits = _flag(point, "dt_within_run_limits")
        beyond = " and dt beyond the run's own limits" if limits == 0 else ""
        return [Reason(f"no time-step check of {q}{beyond}", "a repeat at dt/2")]
    if dt == 0:
        return [Reason(f"{q} undecided at dt/2", "a longer repeat at dt/2")]
    if dt < 0:
        return [Reason(f"{q} changes at dt/2", "a smaller dt")]
    return []


def reasons(point: xr.Dataset, quantity: str, timestep: bool = True) -> list[Reason]:
    """Why ``point`` (a dataset selected down to one run) cannot carry a verdict on
    ``quantity``; empty when it can. ``timestep`` False leaves out the time-step check:
    what the run itself cannot carry, whatever its repeat at a smaller dt finds."""
    q = STANDS_FOR.get(quantity, quantity)
    found = []
    failed = _flag(point, "failed")
    failed = _flag(point, "run_failed") if failed is None else failed
    if failed is None:
        found.append(Reason("no blow-up flag", "a summary with failed"))
    elif failed:
        return [Reason("blew up", "a smaller dt")]
    if quantity in UNSTEADY:
        return found
    if timestep:
        found += _timestep_reasons(point, q)
    if q in DRIFTING:
        if f"{q}_stationary" not in point:
            found.append(Reason(f"no stationarity test of {q}", "a summary with "
                                f"{q}_stationary"))
        elif drifts(point, q):
            found.append(Reason(f"{q} drifts", "nothing, if it never becomes steady; "
                                "else a longer run"))
    if q in BLOCKED:
        if f"{q}_plateau" not in point:
            found.append(Reason(f"no plateau flag of {q}", f"a summary with {q}_plateau"))
        elif not has_plateau(point, q):
            found.append(Reason(f"no blocking plateau for {q}", "a longer run"))
    if q in VISCOSITIES:
        balance = _flag(point, "energy_balance_ok")
        if balance is None:
            found.append(Reason("no energy-balance flag", "a summary with energy_balance_ok"))
        elif balance != 1:
            found.append(Reason("energy balance " + ("broken" if balance < 0 else "undecided"),
                                "a smaller dt" if balance < 0 else "a longer run"))
    return found
