"""The time-step check: every point at the reference dt against dt times ``dt_factor``."""

import numpy as np
import xarray as xr

from .config import format_value

CHECKED = ("eta_kin", "eta_pot", "eta_diss", "eta_total")


def _reference_and_small(points: xr.Dataset, dt_factor: float):
    """The runs at the reference dt and at dt * dt_factor, without the dt_factor coordinate."""
    factors = points["dt_factor"].values
    for wanted in (1.0, dt_factor):
        if not np.any(np.isclose(factors, wanted)):
            raise ValueError(f"no runs at dt_factor = {wanted:g} (found {list(factors)})")
    pick = [points.sel(dt_factor=factors[np.isclose(factors, f)][0]).drop_vars("dt_factor")
            for f in (1.0, dt_factor)]
    return pick[0], pick[1]


def timestep_check(points: xr.Dataset, dt_factor: float, n_sigma: float = 2.0) -> xr.Dataset:
    """Verdict per (mach, eta0): do the runs at dt and at dt * dt_factor agree?

    For each seed and each of eta_kin, eta_pot, eta_diss, eta_total:
    z = |eta(dt) - eta(dt f)| / sqrt(se(dt)^2 + se(dt f)^2); a point passes if
    z <= n_sigma for every component and seed. Note that with four components
    at 2 sigma about one point in six fails by chance alone (more when the
    blocking errors are lower bounds): a failure is a flag to look, not proof.
    """
    ref, small = _reference_and_small(points, dt_factor)
    z = {}
    for name in CHECKED:
        diff = np.abs(ref[name] - small[name])
        combined = np.sqrt(ref[f"{name}_stderr"] ** 2 + small[f"{name}_stderr"] ** 2)
        z[name] = xr.where(combined > 0, diff / combined, xr.where(diff == 0, 0.0, np.inf))
        z[name] = z[name].where(np.isfinite(combined), np.inf)
        if "run_failed" in ref:  # a run that blew up compares with nothing
            z[name] = z[name].where((ref["run_failed"] == 0) & (small["run_failed"] == 0), np.inf)
    stacked = xr.concat([z[n] for n in CHECKED], dim="component").assign_coords(component=list(CHECKED))
    worst = stacked.max("component").max("seed")
    ok = (stacked <= n_sigma).all("component").all("seed")
    failed = [[", ".join(str(c) for c in CHECKED
                         if not bool((z[c].sel(mach=m, eta0=e) <= n_sigma).all()))
               for e in ok["eta0"].values] for m in ok["mach"].values]
    check = xr.Dataset({
        "timestep_ok": (("mach", "eta0"), ok.values.astype(np.int8), {
            "long_name": "time-step check passed (1) or failed (0)",
            "criterion": f"|eta(dt) - eta({dt_factor:g} dt)| <= {n_sigma:g} sqrt(se1^2 + se2^2) "
                         f"for {', '.join(CHECKED)} and every seed"}),
        "timestep_max_z": (("mach", "eta0"), worst.values, {
            "long_name": "largest |difference| / combined standard error over components and seeds"}),
        "timestep_failed": (("mach", "eta0"), np.array(failed, dtype=object), {
            "long_name": "components that failed the time-step check (empty: none)"}),
        "timestep_z": (("component", "mach", "eta0", "seed"),
                       stacked.transpose("component", "mach", "eta0", "seed").values),
    }, coords={"mach": ok["mach"].values, "eta0": ok["eta0"].values,
               "seed": ref["seed"].values, "component": list(CHECKED)})
    check.attrs = {"sph_kind": "timestep_check", "dt_factor": float(dt_factor),
                   "n_sigma": float(n_sigma)}
    return check


def timestep_table(points: xr.Dataset, check: xr.Dataset) -> str:
    """The check as CSV: one row per (mach, eta0, seed, component)."""
    ref, small = _reference_and_small(points, check.attrs["dt_factor"])
    rows = ["mach,eta0,seed,component,eta_dt,stderr_dt,eta_small_dt,stderr_small_dt,z,n_sigma,verdict"]
    for m in check["mach"].values:
        for e in check["eta0"].values:
            for s in check["seed"].values:
                for c in CHECKED:
                    where = {"mach": m, "eta0": e, "seed": s}
                    zval = float(check["timestep_z"].sel(component=c, **where))
                    rows.append(",".join([
                        format_value(m), format_value(e), str(int(s)), c,
                        f"{float(ref[c].sel(**where)):.6g}",
                        f"{float(ref[c + '_stderr'].sel(**where)):.3g}",
                        f"{float(small[c].sel(**where)):.6g}",
                        f"{float(small[c + '_stderr'].sel(**where)):.3g}",
                        f"{zval:.3g}", f"{check.attrs['n_sigma']:g}",
                        "pass" if zval <= check.attrs["n_sigma"] else "FAIL"]))
    return "\n".join(rows) + "\n"
