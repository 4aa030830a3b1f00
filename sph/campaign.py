"""A campaign: from many series files to one summary over the (mach, eta0) grid.

Three steps, each a pure function from datasets to a dataset (the CLI and the
Snakemake workflow do the file handling):

1. :func:`analyse_run`: one series file -> one small *point* dataset with
   dimensions (mach, eta0, dt_factor, seed) of length one: the viscosities
   eta_kin, eta_pot, eta_diss, eta_total (eta = -<P_xy>/shear_rate) and the
   energy-balance viscosity eta_energy = <D> / (shear_rate^2 L^2), each with a
   blocking standard error; <rho>; the kurtosis and unit-variance PDF of a_x;
   the mean velocity profile <v_x>(y) against the imposed one.
   The start-up transient is cut first (criterion below) and the cut recorded.
2. :func:`timestep_check`: the points at the reference dt against those at
   dt times ``dt_factor``: for every component,
   |eta(dt) - eta(dt f)| <= n_sigma sqrt(se(dt)^2 + se(dt f)^2).
3. :func:`summarize`: all points (opened together with xarray.open_mfdataset)
   and the verdicts -> the summary with dimensions (mach, eta0), replicas
   (seeds) combined, the provenance of every run kept along the grid.

Transient criterion: :func:`sph.analysis.equilibration_cut` (Chodera 2016, the
cut that maximises the number of uncorrelated samples kept) applied to the
total shear stress P_xy_kin + P_xy_pot + P_xy_diss; every observable of the
run (stress parts, dissipation, density, accelerations) is cut at the same time.

The module also holds the checks of a campaign configuration that a JSON
schema cannot state, and the explanation of schema errors in plain words.
"""

import hashlib
import math

import numpy as np
import xarray as xr

from . import analysis
from .params import ParameterError, Params
from .provenance import PACKAGE_DIR, provenance_attrs

COMPONENTS = ("kin", "pot", "diss")
VISCOSITIES = ("eta_kin", "eta_pot", "eta_diss", "eta_total", "eta_energy")
CHECKED = ("eta_kin", "eta_pot", "eta_diss", "eta_total")
RUN_DIMS = ("mach", "eta0", "dt_factor", "seed")
PROVENANCE_VARIABLES = ("git_commit", "code_sha256", "config_sha256")
KURTOSIS_BLOCKS = 10

# Modules each stage of a campaign depends on, for the code fingerprints that
# make Snakemake re-run a stage when (and only when) its code changes.
_NOT_ENGINE = {"analysis.py", "campaign.py", "figures.py", "findings.py", "bench.py"}
_STAGE_MODULES = {
    "analysis": ("analysis.py", "campaign.py", "findings.py", "io.py", "provenance.py"),
    "figures": ("analysis.py", "figures.py", "io.py"),
}


class ConfigError(ValueError):
    """A campaign configuration is not allowed; the message names the key and the value."""


# --------------------------------------------------------------------------- config


def format_value(value: float) -> str:
    """Canonical text of a grid value in paths and wildcards: 1e-05, 0.0003, 0.1, 3."""
    return f"{float(value):g}"


def stage_fingerprint(stage: str) -> str:
    """sha256 over the package sources a campaign stage depends on.

    ``stage`` is "run" (relaxation and shear runs: every module except the
    analysis, campaign and figure code), "analysis" or "figures". A change to
    the figure code then redraws the figures without re-running the
    simulations. The files themselves record the fingerprint of the whole
    package (``code_sha256``, :func:`sph.provenance.code_fingerprint`).
    """
    if stage == "run":
        names = sorted(p.name for p in PACKAGE_DIR.glob("*.py") if p.name not in _NOT_ENGINE)
    elif stage in _STAGE_MODULES:
        names = sorted(_STAGE_MODULES[stage])
    else:
        raise ValueError(f"unknown stage {stage!r}: run, analysis or figures")
    digest = hashlib.sha256()
    for name in names:
        digest.update(name.encode())
        digest.update((PACKAGE_DIR / name).read_bytes())
    return digest.hexdigest()


def _key_path(path) -> str:
    text = ""
    for part in path:
        text += f"[{part}]" if isinstance(part, int) else (f".{part}" if text else str(part))
    return text or "(top level)"


def _allowed(error) -> str:
    """What the schema allows, in words, for a jsonschema ValidationError."""
    kind, limit = error.validator, error.validator_value
    if kind == "type":
        names = {"number": "a number", "integer": "an integer", "string": "a string",
                 "boolean": "true or false", "array": "a list", "object": "a mapping of keys"}
        text = " or ".join(names.get(t, t) for t in ([limit] if isinstance(limit, str) else limit))
        if isinstance(error.instance, str) and limit in ("number", "integer"):
            text += " (YAML reads 1e-5 as text: write 1.0e-5)"
        return text
    words = {"minimum": f">= {limit}", "maximum": f"<= {limit}",
             "exclusiveMinimum": f"> {limit}", "exclusiveMaximum": f"< {limit}",
             "minItems": f"a list of at least {limit} entr{'y' if limit == 1 else 'ies'}",
             "maxItems": f"a list of at most {limit} entries",
             "uniqueItems": "a list without repeated entries",
             "pattern": f"text matching {limit}", "enum": f"one of {limit}"}
    return words.get(kind, error.message)


def config_error_message(error) -> str:
    """Plain-words message for a failed schema validation: key, value, what is allowed.

    ``error`` is a jsonschema ValidationError or an exception raised while
    handling one (snakemake.utils.validate wraps it in a WorkflowError).
    """
    seen = error
    while seen is not None and not hasattr(seen, "validator"):
        seen = seen.__cause__ or seen.__context__
    if seen is None:
        return f"config error: {error}"
    error = seen
    where = _key_path(error.absolute_path)
    if error.validator == "additionalProperties":
        allowed = sorted(error.schema.get("properties", {}))
        unknown = sorted(set(error.instance) - set(allowed))
        prefix = "" if where == "(top level)" else where + "."
        return (f"config error: unknown key {', '.join(prefix + str(k) for k in unknown)}"
                f" = {', '.join(repr(error.instance[k]) for k in unknown)}: the keys allowed"
                f"{' under ' + where if prefix else ''} are {', '.join(allowed)}")
    if error.validator == "required":
        return f"config error: {where}: {error.message} (keys needed: {', '.join(error.validator_value)})"
    about = error.schema.get("description")
    return (f"config error: {where} = {error.instance!r} is not allowed: it must be "
            f"{_allowed(error)}" + (f" ({about})" if about else ""))


def _in_grid(value, grid) -> bool:
    return any(math.isclose(value, g, rel_tol=1e-9) for g in grid)


def check_config(config: dict) -> None:
    """Rules a schema cannot state; raises :class:`ConfigError` naming the key."""
    shear = config["shear"]
    for key in ("steps", "accel_every"):
        if shear[key] % shear["sample_every"]:
            raise ConfigError(f"config error: shear.{key} = {shear[key]} is not allowed: it must be "
                              f"a multiple of shear.sample_every = {shear['sample_every']}")
    if shear["steps"] // shear["sample_every"] < 20:
        raise ConfigError(f"config error: shear.steps = {shear['steps']} is not allowed: it must "
                          f"give at least 20 records of shear.sample_every = {shear['sample_every']}"
                          " steps (transient cut and error bars need them)")
    if shear["steps"] // shear["accel_every"] < 2:
        raise ConfigError(f"config error: shear.accel_every = {shear['accel_every']} is not "
                          f"allowed: it must be at most half of shear.steps = {shear['steps']}")
    for i, point in enumerate(config["snapshots"]["points"]):
        for key, grid in (("mach", config["mach"]), ("eta0", config["eta0"])):
            if not _in_grid(point[key], grid):
                raise ConfigError(f"config error: snapshots.points[{i}].{key} = {point[key]!r} is "
                                  f"not allowed: it must be one of the grid's {key} {grid}")
    model = config["model"]
    study = config["resolution"]
    for key, kappas, machs in (("model", [model["kappa"]], config["mach"]),
                               ("resolution", study["kappa"], study["mach"])):
        for kappa in kappas:
            for mach in machs:
                try:
                    Params(n_side=model["n_side"], kappa=float(kappa), gamma=float(model["gamma"]),
                           mach=float(mach))
                except ParameterError as err:
                    raise ConfigError(f"config error: {key}: {err}") from None
    for i, mach in enumerate(config["wave"]["mach"]):
        if not _in_grid(mach, config["mach"]):
            raise ConfigError(f"config error: wave.mach[{i}] = {mach!r} is not allowed: it must "
                              f"be one of mach {config['mach']} (the wave starts from its prerun)")
    figures = config["figures"]
    if not _in_grid(figures["pdf_mach"], config["mach"]):
        raise ConfigError(f"config error: figures.pdf_mach = {figures['pdf_mach']!r} is not "
                          f"allowed: it must be one of mach {config['mach']}")
    for i, value in enumerate(figures["pdf_eta0"]):
        if not _in_grid(value, config["eta0"]):
            raise ConfigError(f"config error: figures.pdf_eta0[{i}] = {value!r} is not allowed: "
                              f"it must be one of eta0 {config['eta0']}")


# --------------------------------------------------------------------------- one run


def _kurtosis_with_error(samples: np.ndarray, times: np.ndarray) -> tuple[float, float]:
    """Kurtosis of all samples, and its jackknife error over blocks of sample times.

    Samples taken at the same time (one snapshot of all particles) are
    correlated, so the error is estimated by leaving out contiguous blocks of
    snapshots (at most KURTOSIS_BLOCKS); NaN with fewer than 2 snapshots.
    """
    value = analysis.kurtosis(samples)
    unique = np.unique(times)
    n_blocks = min(KURTOSIS_BLOCKS, unique.size)
    if n_blocks < 2:
        return value, float("nan")
    block_of_time = np.minimum((np.arange(unique.size) * n_blocks) // unique.size, n_blocks - 1)
    block = block_of_time[np.searchsorted(unique, times)]
    leave_out = np.array([analysis.kurtosis(samples[block != b]) for b in range(n_blocks)])
    error = math.sqrt((n_blocks - 1) / n_blocks * np.sum((leave_out - leave_out.mean()) ** 2))
    return value, error


def analyse_run(series: xr.Dataset, bins: int = 81, span: float = 10.0) -> xr.Dataset:
    """Viscosities, density and acceleration statistics of one sheared run.

    A run that blew up (``status`` failed: the partial series that ``sph shear
    --on-failure record`` keeps) is analysed over what it recorded and marked
    ``run_failed`` = 1 with its diagnosis in ``failure``; the summary, the
    figures and the findings then mark the point failed instead of using it.

    The transient is cut by :func:`sph.analysis.equilibration_cut` on the
    total P_xy; records from the cut on, and acceleration samples taken after
    the end of the last discarded record window, are used. Standard errors
    come from blocking (:func:`sph.analysis.block_average`). The PDF of a_x is
    scaled to unit variance (:func:`sph.analysis.scaled_pdf`, ``bins`` bins
    over +-``span`` standard deviations).
    """
    attrs = series.attrs
    shear_rate = float(attrs["shear_rate"])
    box_length = float(attrs["box_length"])
    total = sum(series[f"P_xy_{c}"].values for c in COMPONENTS)
    cut = analysis.equilibration_cut(total)
    time = series["time"].values
    cut_time = float(time[cut - 1]) if cut > 0 else 0.0
    kept = slice(cut, None)
    values = {}
    for c in COMPONENTS:
        values[f"eta_{c}"] = analysis.viscosity(series[f"P_xy_{c}"].values[kept], shear_rate)
    values["eta_total"] = analysis.viscosity(total[kept], shear_rate)
    values["eta_energy"] = analysis.block_average(
        series["dissipation"].values[kept] / (shear_rate**2 * box_length**2))
    values["rho_mean"] = analysis.block_average(series["rho_mean"].values[kept])
    profile = analysis.velocity_profile(series["vx_deviation"].values[kept],
                                        series["y_slab"].values, shear_rate, box_length)
    values["profile_shear_ratio"] = profile.shear_ratio

    accel = series["accel_x"].values.astype(float)
    accel_time = series["sample_time"].values
    after = accel_time > cut_time * (1 + 1e-12)
    if after.sum() >= 2 * bins:
        kurt, kurt_err = _kurtosis_with_error(accel[after], accel_time[after])
        centers, pdf, pdf_err = analysis.scaled_pdf(accel[after], bins=bins, span=span)
    else:  # too few samples to say anything: NaN, never a made-up number
        kurt = kurt_err = float("nan")
        centers = np.linspace(-span, span, bins + 1)
        centers = 0.5 * (centers[1:] + centers[:-1])
        pdf = pdf_err = np.full(bins, np.nan)

    def grid(value, dtype=float):
        return np.full((1, 1, 1, 1), value, dtype=dtype)

    data = {}
    for name, result in values.items():
        data[name] = (RUN_DIMS, grid(result.mean))
        data[f"{name}_stderr"] = (RUN_DIMS, grid(result.stderr))
    record_time = float(attrs["sample_every"]) * float(attrs["dt"])
    data["tau_int_P_xy"] = (RUN_DIMS, grid(
        analysis.integrated_autocorrelation_time(total[kept]) * record_time
        if time.size - cut > 1 else float("nan")))
    data["dt_within_run_limits"] = (RUN_DIMS, grid(int(attrs.get("dt_within_run_limits", -1)),
                                                   np.int8))
    data["eta_total_plateau"] = (RUN_DIMS, grid(int(values["eta_total"].plateau), np.int8))
    data["eta_total_block_size"] = (RUN_DIMS, grid(values["eta_total"].block_size, np.int64))
    data["accel_kurtosis"] = (RUN_DIMS, grid(kurt))
    data["accel_kurtosis_stderr"] = (RUN_DIMS, grid(kurt_err))
    data["accel_samples"] = (RUN_DIMS, grid(int(after.sum()), np.int64))
    data["profile_rms_deviation"] = (RUN_DIMS, grid(profile.rms))
    data["profile_rms_noise"] = (RUN_DIMS, grid(profile.rms_noise))
    data["profile_deviation"] = ((*RUN_DIMS, "y_slab"), profile.mean.reshape(1, 1, 1, 1, -1))
    data["profile_deviation_stderr"] = ((*RUN_DIMS, "y_slab"),
                                        profile.stderr.reshape(1, 1, 1, 1, -1))
    data["accel_pdf"] = ((*RUN_DIMS, "a_bin"), pdf.reshape(1, 1, 1, 1, -1))
    data["accel_pdf_stderr"] = ((*RUN_DIMS, "a_bin"), pdf_err.reshape(1, 1, 1, 1, -1))
    data["transient_cut_index"] = (RUN_DIMS, grid(cut, np.int64))
    data["transient_cut_time"] = (RUN_DIMS, grid(cut_time))
    data["transient_cut_step"] = (RUN_DIMS, grid(int(series["step"].values[cut - 1]) if cut else 0,
                                                 np.int64))
    data["records_kept"] = (RUN_DIMS, grid(time.size - cut, np.int64))
    data["dt"] = (RUN_DIMS, grid(float(attrs["dt"])))
    data["wall_seconds"] = (RUN_DIMS, grid(float(attrs.get("wall_seconds", np.nan))))
    for name in PROVENANCE_VARIABLES:
        data[name] = (RUN_DIMS, grid(str(attrs.get(name, "unknown")), object))
    data["git_dirty"] = (RUN_DIMS, grid(int(attrs.get("git_dirty", -1)), np.int8))
    data["dt_source"] = (RUN_DIMS, grid(str(attrs.get("dt_source", "unknown")), object))
    failed = attrs.get("status") == "failed"
    data["run_failed"] = (RUN_DIMS, grid(int(failed), np.int8))
    data["failure"] = (RUN_DIMS, grid(str(attrs.get("failure", "")) if failed else "", object))
    coords = {"mach": [float(attrs["mach"])], "eta0": [float(attrs["eta0"])],
              "dt_factor": [float(attrs["dt_factor"])], "seed": [int(attrs["seed"])],
              "a_bin": ("a_bin", centers, {"long_name": "a_x / sigma(a_x), bin centre"}),
              "y_slab": ("y_slab", series["y_slab"].values / box_length,
                         {"long_name": "y / L of the slab centre"})}
    point = xr.Dataset(data, coords=coords)
    _describe(point)
    model = {k: attrs[k].item() if hasattr(attrs[k], "item") else attrs[k]
             for k in ("n_side", "n_particles", "kappa", "gamma", "h", "c_s", "rho0",
                       "box_length", "shear_rate", "steps", "sample_every", "accel_every")}
    point.attrs = {"sph_kind": "point", **model,
                   "transient_criterion": "sph.analysis.equilibration_cut on P_xy_kin + P_xy_pot "
                                          "+ P_xy_diss (max effective samples, Chodera 2016)"}
    return point


_DESCRIPTIONS = {
    "eta_kin": "kinetic viscosity -<P_xy_kin>/shear_rate",
    "eta_pot": "potential (conservative) viscosity -<P_xy_pot>/shear_rate",
    "eta_diss": "dissipative viscosity -<P_xy_diss>/shear_rate",
    "eta_total": "total viscosity -<P_xy>/shear_rate",
    "eta_energy": "energy-balance viscosity <D>/(shear_rate^2 L^2)",
    "rho_mean": "mean SPH density",
    "accel_kurtosis": "kurtosis <a^4>/<a^2>^2 of a_x about its mean (Gaussian 3)",
    "transient_cut_time": "time of the transient cut (end of the last discarded record)",
    "profile_shear_ratio": "slope of the mean profile <v_x>(y) over the imposed shear rate",
    "profile_rms_deviation": "rms over slabs of <v_x>(y) - shear_rate (y - L/2), over V0 = "
                             "shear_rate L / 2",
    "profile_rms_noise": "rms over slabs of the standard error of the profile, over V0 "
                         "(the rms deviation that noise alone gives)",
    "profile_deviation": "<v_x>(y) - shear_rate (y - L/2) per slab, over V0 = shear_rate L / 2",
    "tau_int_P_xy": "integrated autocorrelation time of the total P_xy after the cut [time]",
    "dt_within_run_limits": "1 if dt stayed below the force, flow and friction limits met in "
                            "the run",
    "transient_cut_step": "step of the transient cut",
    "eta_total_plateau": "1 if blocking found a plateau for eta_total (else its error is a "
                         "lower bound: the run is too short for its correlation time)",
    "transient_cut_index": "index of the first record kept",
    "run_failed": "1 if the run blew up (its values come from the records before the failure)",
    "failed": "1 if a run at the reference dt blew up: its values are not to be used",
    "failure": "diagnosis of the blow-up (empty: none)",
}


def _describe(ds: xr.Dataset) -> None:
    for name, text in _DESCRIPTIONS.items():
        for var, suffix in ((name, ""), (f"{name}_stderr", " (standard error)")):
            if var in ds:
                ds[var].attrs["long_name"] = text + suffix
                if name.startswith("eta"):
                    ds[var].attrs["units"] = "mass length-1 time-1"
    if "eta_kin_stderr" in ds:
        for name in VISCOSITIES + ("rho_mean",):
            ds[f"{name}_stderr"].attrs["method"] = "Flyvbjerg-Petersen blocking after the transient cut"
    if "accel_kurtosis_stderr" in ds:
        ds["accel_kurtosis_stderr"].attrs["method"] = (
            f"jackknife over up to {KURTOSIS_BLOCKS} blocks of sample times")


def open_points(paths) -> xr.Dataset:
    """All point files of a campaign as one dataset over (mach, eta0, dt_factor, seed)."""
    with xr.open_mfdataset([str(p) for p in paths], combine="by_coords",
                           combine_attrs="drop_conflicts", engine="netcdf4") as ds:
        return ds.load()


# --------------------------------------------------------------------------- time step


def _reference_and_small(points: xr.Dataset, dt_factor: float):
    """The runs at the reference dt and at dt * dt_factor, without the dt_factor coordinate."""
    factors = points["dt_factor"].values
    for wanted in (1.0, dt_factor):
        if not np.any(np.isclose(factors, wanted)):
            raise ValueError(f"no runs at dt_factor = {wanted:g} (found {list(factors)})")
    pick = [points.sel(dt_factor=factors[np.isclose(factors, f)][0]).drop_vars("dt_factor")
            for f in (1.0, dt_factor)]
    return pick[0], pick[1]


def timestep_check(points: xr.Dataset, dt_factor: float, n_sigma: float) -> xr.Dataset:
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


# --------------------------------------------------------------------------- summary


def summarize(points: xr.Dataset, check: xr.Dataset, config: dict, inputs=()) -> xr.Dataset:
    """The campaign summary over (mach, eta0) at the reference time step.

    Replicas (seeds) are combined: means are averaged, standard errors combined
    as sqrt(sum se^2) / n_seeds (independent replicas), PDFs pooled with the
    sample counts as weights. Every per-run quantity, the provenance included,
    is also kept as ``run_<name>`` over (mach, eta0, dt_factor, seed).
    """
    ref = points.sel(dt_factor=1.0).drop_vars("dt_factor")
    n_seeds = ref.sizes["seed"]
    out = xr.Dataset(coords={"mach": points["mach"].values, "eta0": points["eta0"].values})
    for name in VISCOSITIES + ("rho_mean", "accel_kurtosis", "profile_shear_ratio",
                               "profile_deviation"):
        out[name] = ref[name].mean("seed")
        out[f"{name}_stderr"] = np.sqrt((ref[f"{name}_stderr"] ** 2).sum("seed")) / n_seeds
    for name in ("profile_rms_deviation", "profile_rms_noise"):
        out[name] = ref[name].mean("seed")
    weights = ref["accel_samples"].astype(float)
    total = weights.sum("seed")
    out["accel_samples"] = ref["accel_samples"].sum("seed")
    out["accel_pdf"] = (ref["accel_pdf"] * weights).sum("seed") / total
    out["accel_pdf_stderr"] = np.sqrt(((ref["accel_pdf_stderr"] * weights) ** 2).sum("seed")) / total
    out = out.assign_coords(a_bin=points["a_bin"], y_slab=points["y_slab"])
    out["tau_int_P_xy"] = ref["tau_int_P_xy"].mean("seed")
    out["dt_within_run_limits"] = points["dt_within_run_limits"].min(("seed", "dt_factor"))
    out["transient_cut_time"] = ref["transient_cut_time"].max("seed")
    out["transient_cut_step"] = ref["transient_cut_step"].max("seed")
    for name in ("timestep_ok", "timestep_max_z", "timestep_failed"):
        out[name] = check[name].reindex_like(out[["mach", "eta0"]])
    out["failed"] = ref["run_failed"].max("seed")
    run_vars = [v for v in points.data_vars
                if "a_bin" not in points[v].dims and "y_slab" not in points[v].dims]
    for name in run_vars:
        out[f"run_{name}"] = points[name]
    _describe(out)
    out["transient_cut_time"].attrs["long_name"] += " (latest over seeds)"
    out["accel_pdf"].attrs["long_name"] = "PDF of a_x / sigma after the transient cut"
    for name in PROVENANCE_VARIABLES:
        out[f"run_{name}"].attrs["long_name"] = f"{name} of each run"
    keep = {k: v for k, v in points.attrs.items()
            if k in ("n_side", "n_particles", "kappa", "gamma", "h", "rho0", "box_length",
                     "shear_rate", "steps", "sample_every", "accel_every", "transient_criterion")}
    out.attrs = {"sph_kind": "summary", **keep,
                 "reference_dt_factor": 1.0, "timestep_dt_factor": check.attrs["dt_factor"],
                 "timestep_n_sigma": check.attrs["n_sigma"], "seeds_combined": n_seeds,
                 **provenance_attrs(config, inputs=inputs,
                                    what="Summary of an SPH shear-viscosity campaign")}
    return out


# --------------------------------------------------------------------------- resolution


def resolution_summary(points: list[xr.Dataset], config: dict, inputs=()) -> xr.Dataset:
    """Points of runs at several kappa = h / dx (reference dt, one seed) over
    (kappa, mach, eta0): the viscosities with their errors, <rho>, provenance."""
    names = [n for v in VISCOSITIES + ("rho_mean",) for n in (v, f"{v}_stderr")]
    names += ["eta_total_plateau", "tau_int_P_xy", "run_failed", *PROVENANCE_VARIABLES]
    rows = []
    for p in points:
        row = p[names].isel(dt_factor=0, seed=0, drop=True)
        rows.append(row.expand_dims(kappa=[float(p.attrs["kappa"])]))
    out = xr.combine_by_coords(rows, combine_attrs="drop")
    _describe(out)
    out["kappa"].attrs["long_name"] = "kernel support over particle spacing, h / dx"
    out.attrs = {"sph_kind": "resolution_summary",
                 **{k: points[0].attrs[k] for k in ("n_side", "n_particles", "gamma", "rho0",
                                                    "box_length", "shear_rate", "steps")},
                 **provenance_attrs(config, inputs=inputs,
                                    what="Resolution study: viscosities against kappa")}
    return out


# --------------------------------------------------------------------------- shear waves


def wave_summary(waves: list[xr.Dataset], inputs=()) -> xr.Dataset:
    """Decay fits of shear-wave runs over (mach, eta0): eta_eff = rho0 rate / k^2.

    The noise level of each amplitude is the rms of its out-of-phase (cosine)
    projection; :func:`sph.analysis.fit_decay` flags runs that ring or do not
    decay exponentially, and their eta_eff is kept but marked invalid.
    """
    rows = []
    for w in waves:
        a = w.attrs
        fit = analysis.fit_decay(w["time"].values, w["amplitude_sin"].values,
                                 noise=float(np.std(w["amplitude_cos"].values)))
        scale = float(a["rho0"]) / float(a["wave_number"]) ** 2
        rows.append((float(a["mach"]), float(a["eta0"]), fit.rate * scale,
                     fit.rate_stderr * scale, fit, str(a.get("code_sha256", "unknown"))))
    machs = sorted({r[0] for r in rows})
    eta0s = sorted({r[1] for r in rows})
    shape = (len(machs), len(eta0s))
    out = {name: np.full(shape, np.nan) for name in ("eta_eff", "eta_eff_stderr", "fit_t_end")}
    flags = {name: np.zeros(shape, np.int8) for name in ("fit_valid", "oscillating")}
    reason = np.full(shape, "not run", dtype=object)
    for mach, eta0, eta, err, fit, _ in rows:
        i, j = machs.index(mach), eta0s.index(eta0)
        out["eta_eff"][i, j], out["eta_eff_stderr"][i, j] = eta, err
        out["fit_t_end"][i, j] = fit.t_end
        flags["fit_valid"][i, j], flags["oscillating"][i, j] = fit.valid, fit.oscillating
        reason[i, j] = fit.reason or "valid"
    dims = ("mach", "eta0")
    ds = xr.Dataset({**{k: (dims, v) for k, v in out.items()},
                     **{k: (dims, v) for k, v in flags.items()}, "fit_reason": (dims, reason)},
                    coords={"mach": machs, "eta0": eta0s})
    ds["eta_eff"].attrs = {"long_name": "viscosity from the shear-wave decay, rho0 rate / k^2",
                           "units": "mass length-1 time-1"}
    ds.attrs = {"sph_kind": "wave_summary",
                **provenance_attrs({"waves": [str(p) for p in inputs]}, inputs=inputs,
                                   what="Shear-wave decay fits")}
    return ds
