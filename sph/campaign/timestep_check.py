"""The time-step check: every point at the reference dt against dt times ``dt_factor``.

The run at the smaller step continues from the end of the run at dt (``sph shear
--continue-from``; the workflow gives it ``timestep_check.steps`` steps, by default
as many as the run at dt, half its physical time at dt_factor 0.5), and cuts its own
transient. The two kept windows follow each other in time, so the check compares the
same state of the flow at two time steps. Their means are independent to a good
approximation: with a correlation time tau of the stress much shorter than the windows
T1, T2, the correlation of the two means is about tau / (2 sqrt(T1 T2)), so the
combined error is sqrt(se(dt)^2 + se(f dt)^2).

The verdict is an equivalence test per quantity (:func:`sph.analysis.verdict.equivalent`),
each against its own size: for eta_kin, eta_pot, eta_diss, eta_total, eta_energy, <rho>
and the kurtoses of a_x and c_x, and every seed,

    equivalent  when |eta(f dt) - eta(dt)| + z sigma <= margin,
    different   when |eta(f dt) - eta(dt)| - z sigma >  margin,
    undecided   otherwise,

with the margins of :data:`sph.analysis.verdict.MARGINS` (3% of a viscosity's own size,
with a floor in eta0 where it is consistent with zero) and z = 2, or, for a repeat that
stopped at the first of several looks to decide (:mod:`sph.campaign.sequential`), the z
of that many looks. Large error bars therefore
leave a check undecided; they never pass it. A quantity that the run at f dt cannot
measure (it drifts there, or its blocking found no plateau) is at best undecided. Every
quantity is different when either run blew up, broke its energy balance or had
dissipation bursts (the signs of a step too large for the friction,
:mod:`sph.analysis.point`).
"""

import numpy as np
import xarray as xr

from ..analysis.gates import balance_broken, blew_up, drifts, has_plateau
from ..analysis.point import BURST_RATIO
from ..analysis.verdict import CODE, DISAGREES, MARGINS, equivalent, z_for_looks
from ..data.contract import format_value
from ..data.variables import VERDICT_FLAGS
from ..errors import ParameterError, positive_int

CHECKED = ("eta_kin", "eta_pot", "eta_diss", "eta_total", "eta_energy", "rho_mean",
           "accel_kurtosis", "velocity_kurtosis")
#: the check's words for the verdict codes
WORDS = {1: "equivalent", 0: "undecided", -1: "different"}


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


def _values(run: xr.Dataset, name: str) -> np.ndarray:
    return _grid(run[name])


def _grid(values: xr.DataArray) -> np.ndarray:
    """``values`` over (mach, eta0, seed), the check's order."""
    return values.transpose("mach", "eta0", "seed").values


def _run_problems(ref: xr.Dataset, small: xr.Dataset, burst_ratio: float) -> np.ndarray:
    """Per (mach, eta0, seed): what is wrong with either run, '' if nothing."""
    problems = np.full(ref["eta_total"].transpose("mach", "eta0", "seed").shape, "", dtype=object)
    for label, run in (("dt", ref), ("small dt", small)):
        found = [(_grid(blew_up(run)), "blew up"),
                 (_grid(balance_broken(run)), "energy balance broken")]
        if "dissipation_burst_ratio" in run:
            found.append((~(_values(run, "dissipation_burst_ratio") <= burst_ratio),
                          "dissipation bursts"))
        for bad, word in found:
            for index in zip(*np.nonzero(bad)):
                problems[index] = "; ".join(p for p in (problems[index], f"{word} at {label}") if p)
    return problems


def _own_gates(small: xr.Dataset, name: str) -> tuple[np.ndarray, np.ndarray]:
    """Whether the run at the small dt measures ``name``: (it does not drift beyond its
    margin, its blocking has a plateau)."""
    shape = _values(small, "eta_total").shape
    stationary, plateau = np.ones(shape, bool), np.ones(shape, bool)
    if f"{name}_stationary" in small:
        stationary = ~_grid(drifts(small, name))
    if f"{name}_plateau" in small:
        plateau = _grid(has_plateau(small, name))
    return stationary, plateau


def timestep_check(points: xr.Dataset, dt_factor: float, looks: int = 1,
                   burst_ratio: float | None = None) -> xr.Dataset:
    """Verdict per (component, mach, eta0): are the runs at dt and at dt * dt_factor
    equivalent? See the module docstring. ``looks``: the tests of a sequential repeat
    (:mod:`sph.campaign.sequential`), whose z this check uses too. ``timestep_verdict`` is the worst over seeds
    (1 equivalent, 0 undecided, -1 different); ``timestep_ok`` is 1 where every
    component is equivalent; ``timestep_z`` keeps the differences in combined standard
    errors, ``timestep_rel`` as fractions of the quantity's own size at dt."""
    z_used = z_for_looks(positive_int("looks", looks))
    ref, small = _reference_and_small(points, dt_factor)
    rho0 = float(points.attrs.get("rho0", 1.0))
    eta0 = ref["eta0"].values[None, :, None]
    problems = _run_problems(ref, small, BURST_RATIO if burst_ratio is None else burst_ratio)
    broken = problems != ""
    z, rel, margin, code = ({} for _ in range(4))
    for name in CHECKED:
        at_dt, at_small = _values(ref, name), _values(small, name)
        diff = at_small - at_dt
        sigma = np.hypot(_values(ref, f"{name}_stderr"), _values(small, f"{name}_stderr"))
        margin[name] = np.vectorize(lambda v, e: MARGINS[name].of(v, e, rho0))(at_dt, eta0)
        verdicts = np.vectorize(lambda d, s, m: equivalent(d, s, m, z_used).code)(
            diff, sigma, margin[name])
        stationary, plateau = _own_gates(small, name)
        verdicts = np.where(stationary & plateau, verdicts, np.minimum(verdicts, 0))
        code[name] = np.where(broken, CODE[DISAGREES], verdicts).astype(np.int8)
        with np.errstate(divide="ignore", invalid="ignore"):
            z[name] = np.where(sigma > 0, diff / sigma, np.where(diff == 0, 0.0, np.inf))
            rel[name] = np.where(at_dt != 0, diff / np.abs(at_dt), np.inf)

    def stack(table):
        return np.stack([table[n] for n in CHECKED])

    worst = stack(code).min(axis=-1)
    ok = (worst == 1).all(axis=0)
    failed = np.empty(ok.shape, dtype=object)
    for i, j in np.ndindex(ok.shape):
        parts = [f"{n} {WORDS[int(worst[k, i, j])]} ({100 * np.nanmax(np.abs(rel[n][i, j])):.2g}%, "
                 f"z {np.nanmax(np.abs(z[n][i, j])):.2g})"
                 for k, n in enumerate(CHECKED) if worst[k, i, j] != 1]
        failed[i, j] = "; ".join(parts + sorted({p for p in problems[i, j] if p}))
    dims3, dims4 = ("mach", "eta0"), ("component", "mach", "eta0", "seed")
    check = xr.Dataset({
        "timestep_ok": (dims3, ok.astype(np.int8), {
            "long_name": "time-step check passed (1: every component equivalent) or not (0)"}),
        "timestep_verdict": (("component", *dims3), worst, {
            "long_name": f"equivalence of each component at dt and {dt_factor:g} dt, worst "
                         "over seeds", **VERDICT_FLAGS,
            "criterion": f"|diff| + {z_used:.3g} sigma <= margin (1), |diff| - {z_used:.3g} "
                         "sigma > margin "
                         "(-1), else 0; margins of sph.analysis.verdict.MARGINS; -1 also when "
                         "either run blew up, broke its energy balance or had dissipation "
                         "bursts, at best 0 when the small-dt run drifts or has no plateau"}),
        "timestep_max_z": (dims3, np.nanmax(np.abs(stack(z)), axis=(0, 3)), {
            "long_name": "largest |difference| / combined standard error over components and seeds"}),
        "timestep_max_rel": (dims3, np.nanmax(np.abs(stack(rel)), axis=(0, 3)), {
            "long_name": "largest |difference| / own size at dt over components and seeds"}),
        "timestep_failed": (dims3, failed, {
            "long_name": "what is not equivalent in the time-step check (empty: nothing)"}),
        "timestep_z": (dims4, stack(z)),
        "timestep_rel": (dims4, stack(rel)),
        "timestep_margin": (dims4, stack(margin)),
        "timestep_equivalent": (dims4, stack(code)),
        "timestep_run_problems": (("mach", "eta0", "seed"), problems),
        "timestep_steps_run": (("mach", "eta0", "seed"), _values(small, "steps_run"), {
            "long_name": "steps the run at the small dt made"}),
        "timestep_stop_reason": (("mach", "eta0", "seed"), _values(small, "stop_reason"), {
            "long_name": "why the run at the small dt stopped"}),
    }, coords={"mach": ref["mach"].values, "eta0": ref["eta0"].values,
               "seed": ref["seed"].values, "component": list(CHECKED)})
    check.attrs = {"sph_kind": "timestep_check", "dt_factor": float(dt_factor), "z": z_used,
                   "looks": looks}
    return check


def timestep_table(points: xr.Dataset, check: xr.Dataset) -> str:
    """The check as CSV: one row per (mach, eta0, seed, component), with its verdict."""
    ref, small = _reference_and_small(points, check.attrs["dt_factor"])
    rows = ["mach,eta0,seed,component,value_dt,stderr_dt,value_small_dt,stderr_small_dt,z,"
            "rel_diff,margin,runs,small_dt_steps,small_dt_stopped,verdict"]
    for m in check["mach"].values:
        for e in check["eta0"].values:
            for s in check["seed"].values:
                where = {"mach": m, "eta0": e, "seed": s}
                runs = str(check["timestep_run_problems"].sel(**where).values)
                stopped = (str(int(check["timestep_steps_run"].sel(**where))),
                           f'"{check["timestep_stop_reason"].sel(**where).values}"')
                for c in CHECKED:
                    at = {"component": c, **where}
                    rows.append(",".join([
                        format_value(m), format_value(e), str(int(s)), c,
                        f"{float(ref[c].sel(**where)):.6g}",
                        f"{float(ref[c + '_stderr'].sel(**where)):.3g}",
                        f"{float(small[c].sel(**where)):.6g}",
                        f"{float(small[c + '_stderr'].sel(**where)):.3g}",
                        f"{float(check['timestep_z'].sel(**at)):.3g}",
                        f"{float(check['timestep_rel'].sel(**at)):.3g}",
                        f"{float(check['timestep_margin'].sel(**at)):.3g}",
                        f'"{runs or "ok"}"', *stopped,
                        WORDS[int(check["timestep_equivalent"].sel(**at))]]))
    return "\n".join(rows) + "\n"

