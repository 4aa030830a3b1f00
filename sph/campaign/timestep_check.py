"""The time-step check: every point at the reference dt against dt times ``dt_factor``.

The run at the smaller step continues from the end of the run at dt (``sph shear
--continue-from``; the workflow gives it ``timestep_check.steps`` steps, by default
as many as the run at dt, half its physical time at dt_factor 0.5), and cuts its own
transient. The two kept windows follow each other in time, so the check compares the
same state of the flow at two time steps, at about half the cost of a second run over
the same physical time from the relaxed state; a flow that still drifts at the end of
the run at dt fails the stationarity test, which makes its findings undecided anyway.
Their means are independent to a good approximation: with a correlation time tau of
the stress much shorter than the windows T1, T2, the correlation of the two means is
about tau / (2 sqrt(T1 T2)), which the transient cut of the second lowers further, so
the combined error is sqrt(se(dt)^2 + se(f dt)^2). The verdict is an equivalence test
with a practical tolerance: for every component
eta_kin, eta_pot, eta_diss, eta_total and eta_energy and every seed,

    |eta(dt) - eta(f dt)| <= max(n_sigma sqrt(se(dt)^2 + se(f dt)^2), rel_tol |eta_total(dt)|),

so that a difference of no practical size passes where the errors are tiny, and
a large one fails even where they are large. A point fails too when either run
blew up, broke its energy balance or had dissipation bursts (the signs of a step
too large for the friction, :mod:`sph.analysis.point`).
"""

import math

import numpy as np
import xarray as xr

from ..analysis.point import BURST_RATIO
from ..data.contract import format_value
from ..errors import ParameterError

CHECKED = ("eta_kin", "eta_pot", "eta_diss", "eta_total", "eta_energy")
#: per-run flags that fail the check when either run lacks them (value 1 is good)
RUN_FLAGS = {"run_failed": 0, "energy_balance_ok": 1}


def _reference_and_small(points: xr.Dataset, dt_factor: float):
    """The runs at the reference dt and at dt * dt_factor, without the dt_factor coordinate."""
    factors = points["dt_factor"].values
    for wanted in (1.0, dt_factor):
        if not np.any(np.isclose(factors, wanted)):
            raise ParameterError(f"--dt-factor {dt_factor:g}: the points given have no runs at "
                                 f"dt_factor = {wanted:g} (they have {', '.join(f'{f:g}' for f in factors)})")
    pick = [points.sel(dt_factor=factors[np.isclose(factors, f)][0]).drop_vars("dt_factor")
            for f in (1.0, dt_factor)]
    return pick[0], pick[1]


def _run_problems(ref: xr.Dataset, small: xr.Dataset, burst_ratio: float) -> np.ndarray:
    """Per (mach, eta0, seed): what is wrong with either run, '' if nothing."""
    words = {"run_failed": "blew up", "energy_balance_ok": "energy balance broken"}
    shape = ref["eta_total"].transpose("mach", "eta0", "seed").shape
    problems = np.full(shape, "", dtype=object)
    for label, run in (("dt", ref), ("small dt", small)):
        found = []
        for flag, good in RUN_FLAGS.items():
            if flag in run:
                found.append((run[flag].transpose("mach", "eta0", "seed").values != good,
                              words[flag]))
        if "dissipation_burst_ratio" in run:
            ratio = run["dissipation_burst_ratio"].transpose("mach", "eta0", "seed").values
            found.append((~(ratio <= burst_ratio), "dissipation bursts"))
        for bad, word in found:
            for index in zip(*np.nonzero(bad)):
                problems[index] = "; ".join(p for p in (problems[index], f"{word} at {label}") if p)
    return problems


def timestep_check(points: xr.Dataset, dt_factor: float, n_sigma: float = 2.0,
                   rel_tol: float = 0.01, burst_ratio: float | None = None) -> xr.Dataset:
    """Verdict per (mach, eta0): are the runs at dt and at dt * dt_factor equivalent?

    See the module docstring for the criterion. ``timestep_z`` keeps the
    differences in combined standard errors and ``timestep_rel`` as fractions of
    |eta_total(dt)|, per component and seed.
    """
    for name, value in (("n_sigma", n_sigma), ("rel_tol", rel_tol)):
        if not (math.isfinite(value) and value >= 0):
            raise ParameterError(f"{name} = {value!r} is not allowed: a finite number >= 0")
    ref, small = _reference_and_small(points, dt_factor)
    scale = np.abs(ref["eta_total"])
    z, rel, within = {}, {}, {}
    for name in CHECKED:
        diff = np.abs(ref[name] - small[name])
        combined = np.sqrt(ref[f"{name}_stderr"] ** 2 + small[f"{name}_stderr"] ** 2)
        z[name] = xr.where(combined > 0, diff / combined, xr.where(diff == 0, 0.0, np.inf))
        rel[name] = xr.where(scale > 0, diff / scale, np.inf)
        within[name] = (diff <= np.maximum(n_sigma * combined, rel_tol * scale)) & np.isfinite(diff)
    problems = _run_problems(ref, small, BURST_RATIO if burst_ratio is None else burst_ratio)

    def stack(table):
        return (xr.concat([table[n] for n in CHECKED], dim="component")
                .assign_coords(component=list(CHECKED)).transpose("component", "mach", "eta0", "seed"))

    equivalent = stack(within)
    runs_ok = xr.DataArray(problems == "", dims=("mach", "eta0", "seed"),
                           coords={"mach": ref["mach"], "eta0": ref["eta0"], "seed": ref["seed"]})
    ok = (equivalent.all("component") & runs_ok).all("seed")
    failed = []
    for i, m in enumerate(ok["mach"].values):
        row = []
        for j, e in enumerate(ok["eta0"].values):
            names = [c for c in CHECKED if not bool(within[c].sel(mach=m, eta0=e).all())]
            notes = sorted({p for p in problems[i, j] if p})
            row.append(", ".join(names + notes))
        failed.append(row)
    check = xr.Dataset({
        "timestep_ok": (("mach", "eta0"), ok.values.astype(np.int8), {
            "long_name": "time-step check passed (1) or failed (0)",
            "criterion": f"|eta(dt) - eta({dt_factor:g} dt)| <= max({n_sigma:g} sqrt(se1^2 + "
                         f"se2^2), {rel_tol:g} |eta_total(dt)|) for {', '.join(CHECKED)} and "
                         "every seed, and neither run blew up, broke its energy balance or "
                         "had dissipation bursts"}),
        "timestep_max_z": (("mach", "eta0"), stack(z).max(("component", "seed")).values, {
            "long_name": "largest |difference| / combined standard error over components and seeds"}),
        "timestep_max_rel": (("mach", "eta0"), stack(rel).max(("component", "seed")).values, {
            "long_name": "largest |difference| / |eta_total(dt)| over components and seeds"}),
        "timestep_failed": (("mach", "eta0"), np.array(failed, dtype=object), {
            "long_name": "what failed the time-step check (empty: nothing)"}),
        "timestep_z": (("component", "mach", "eta0", "seed"), stack(z).values),
        "timestep_rel": (("component", "mach", "eta0", "seed"), stack(rel).values),
        "timestep_equivalent": (("component", "mach", "eta0", "seed"),
                                equivalent.values.astype(np.int8)),
        "timestep_run_problems": (("mach", "eta0", "seed"), problems),
    }, coords={"mach": ok["mach"].values, "eta0": ok["eta0"].values,
               "seed": ref["seed"].values, "component": list(CHECKED)})
    check.attrs = {"sph_kind": "timestep_check", "dt_factor": float(dt_factor),
                   "n_sigma": float(n_sigma), "rel_tol": float(rel_tol)}
    return check


def timestep_table(points: xr.Dataset, check: xr.Dataset) -> str:
    """The check as CSV: one row per (mach, eta0, seed, component)."""
    ref, small = _reference_and_small(points, check.attrs["dt_factor"])
    rows = ["mach,eta0,seed,component,eta_dt,stderr_dt,eta_small_dt,stderr_small_dt,z,"
            "rel_diff,n_sigma,rel_tol,runs,verdict"]
    for m in check["mach"].values:
        for e in check["eta0"].values:
            for s in check["seed"].values:
                where = {"mach": m, "eta0": e, "seed": s}
                runs = str(check["timestep_run_problems"].sel(**where).values)
                for c in CHECKED:
                    good = bool(check["timestep_equivalent"].sel(component=c, **where)) and not runs
                    rows.append(",".join([
                        format_value(m), format_value(e), str(int(s)), c,
                        f"{float(ref[c].sel(**where)):.6g}",
                        f"{float(ref[c + '_stderr'].sel(**where)):.3g}",
                        f"{float(small[c].sel(**where)):.6g}",
                        f"{float(small[c + '_stderr'].sel(**where)):.3g}",
                        f"{float(check['timestep_z'].sel(component=c, **where)):.3g}",
                        f"{float(check['timestep_rel'].sel(component=c, **where)):.3g}",
                        f"{check.attrs['n_sigma']:g}", f"{check.attrs['rel_tol']:g}",
                        f'"{runs or "ok"}"', "pass" if good else "FAIL"]))
    return "\n".join(rows) + "\n"
