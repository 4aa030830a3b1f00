"""Summaries of a campaign: the points over (mach, eta0) with the time-step verdicts,
the studies over kappa, over N and over schemes, and the shear-wave fits.

Each is a pure function from datasets to a dataset; the CLI and the Snakemake
workflow do the file handling. Replicas (seeds) are combined, and the
provenance of every run is kept along the grid.
"""

import numpy as np
import xarray as xr

from ..analysis import statistics as analysis
from ..analysis.gates import balance_broken, blew_up
from ..data.contract import MODEL_ATTRS, STUDIES
from ..data.variables import (EXTRA_DIMS, MAX, MEAN, MEAN_STDERR, POINT, POOLED,
                              PROVENANCE_VARIABLES, SUM, VISCOSITIES, WORST, WORST_AT_ANY_DT,
                              Variable, describe, describe_summary)
from ..data.netcdf import read_dataset
from ..data.provenance import provenance_attrs
from ..errors import FileContractError, ParameterError


def open_points(paths) -> xr.Dataset:
    """All point files of a campaign as one dataset over (mach, eta0, dt_factor, seed);
    a file of another kind, or files that do not combine into one grid (the same point
    twice with other values), are refused naming them. Each file is read once, into
    memory."""
    points = [read_dataset(path, kind="point") for path in paths]
    try:
        return xr.combine_by_coords(points, data_vars="all", join="outer",
                                    compat="no_conflicts", combine_attrs="drop_conflicts")
    except (xr.MergeError, ValueError) as err:
        raise FileContractError(f"the point files {', '.join(map(str, paths))} do not combine "
                                f"into one grid over (mach, eta0, dt_factor, seed): "
                                f"{str(err).splitlines()[0]}") from None


def replica_spread(runs: xr.Dataset) -> xr.Dataset:
    """Per (mach, eta0), from the reference-dt runs of every seed there (NaN where a seed
    did not run): the number of replicas, and per viscosity the standard deviation of
    their means across seeds (``<name>_replica_sd``) beside the rms of their blocking
    errors (``<name>_run_stderr``). If the blocking errors are honest the two agree, within
    the chi spread of a standard deviation of that many replicas; NaN below 2 replicas."""
    count = runs["eta_total"].count("seed")
    out = xr.Dataset({"replica_count": count.astype(np.int64)})
    for name in VISCOSITIES:
        out[f"{name}_replica_sd"] = runs[name].std("seed", ddof=1).where(count >= 2)
        out[f"{name}_run_stderr"] = np.sqrt((runs[f"{name}_stderr"] ** 2).mean("seed")).where(
            count >= 2)
    return out


#: per-run flags that gate the findings (:mod:`sph.analysis.gates`), kept per point as the
#: worst over seeds
GATE_FLAGS = tuple(v.name for v in POINT if v.across_seeds == WORST)


def _mean_with_stderr(ref: xr.Dataset, v: Variable) -> dict:
    """The mean over seeds, and its error sqrt(sum se^2) / seeds (independent replicas)."""
    error = np.sqrt((ref[f"{v.name}_stderr"] ** 2).sum("seed")) / ref.sizes["seed"]
    return {v.in_summary: ref[v.name].mean("seed"), f"{v.in_summary}_stderr": error}


def _pooled(ref: xr.Dataset, v: Variable) -> dict:
    """The seeds' values pooled with the weights ``v.weights`` (a PDF by its samples)."""
    weight = ref[v.weights].astype(float)
    total = weight.sum("seed")
    error = np.sqrt(((ref[f"{v.name}_stderr"] * weight) ** 2).sum("seed")) / total
    return {v.in_summary: (ref[v.name] * weight).sum("seed") / total,
            f"{v.in_summary}_stderr": error}


#: the reductions of :data:`sph.data.variables.REDUCTIONS` but per run only: (the runs at
#: the reference dt, the runs at every dt, the variable) -> its summary variables
_ACROSS_SEEDS = {
    MEAN_STDERR: lambda ref, every, v: _mean_with_stderr(ref, v),
    MEAN: lambda ref, every, v: {v.in_summary: ref[v.name].mean("seed")},
    SUM: lambda ref, every, v: {v.in_summary: ref[v.name].sum("seed")},
    MAX: lambda ref, every, v: {v.in_summary: ref[v.name].max("seed")},
    WORST: lambda ref, every, v: {v.in_summary: ref[v.name].min("seed")},
    WORST_AT_ANY_DT: lambda ref, every, v: {v.in_summary: every[v.name].min(("seed", "dt_factor"))},
    POOLED: lambda ref, every, v: _pooled(ref, v),
}


def combine_seeds(points: xr.Dataset, registry=POINT) -> xr.Dataset:
    """The point variables per (mach, eta0), combined over the seeds of the reference dt
    as ``registry`` says of each (:data:`sph.data.variables.REDUCTIONS`), with the bins of
    the points."""
    ref = points.sel(dt_factor=1.0).drop_vars("dt_factor")
    out = xr.Dataset(coords={"mach": points["mach"].values, "eta0": points["eta0"].values})
    for variable in registry:
        if variable.across_seeds in _ACROSS_SEEDS:
            out = out.assign(_ACROSS_SEEDS[variable.across_seeds](ref, points, variable))
    return out.assign_coords({dim: points[dim] for dim in EXTRA_DIMS})


def _trusted_runs(ref: xr.Dataset, replicas: xr.Dataset | None) -> tuple[xr.Dataset, xr.DataArray]:
    """The viscosities of the reference-dt runs, the grid's seeds and the replicas, with
    every run that blew up, broke its energy balance or drifts (each decided) set to NaN:
    a replica known to be bad does not enter the spread. Also the number of runs per
    (mach, eta0) before that."""
    numbers = [n for v in VISCOSITIES for n in (v, f"{v}_stderr")]
    flags = ["run_failed", "energy_balance_ok", "stationary"]
    runs = ref[numbers + flags]
    if replicas is not None:
        others = replicas.sel(dt_factor=1.0).drop_vars("dt_factor")[numbers + flags]
        runs = xr.combine_by_coords([runs, others], join="outer", combine_attrs="drop")
    good = ~blew_up(runs) & ~balance_broken(runs) & (runs["stationary"] == 1)
    return runs[numbers].where(good), runs["eta_total"].count("seed")


def summarize(points: xr.Dataset, check: xr.Dataset, config: dict, inputs=(),
              replicas: xr.Dataset | None = None) -> xr.Dataset:
    """The campaign summary over (mach, eta0) at the reference time step.

    Replicas (seeds) are combined by :func:`combine_seeds`: means are averaged, standard
    errors combined as sqrt(sum se^2) / n_seeds (independent replicas), PDFs pooled with
    the sample counts as weights, flags kept as the worst. Every per-run quantity, the
    provenance included, is also kept as ``run_<name>`` over (mach, eta0, dt_factor,
    seed). ``replicas`` (points of other seeds at some (mach, eta0), reference dt) enter only
    :func:`replica_spread`, with the grid's own seeds.
    """
    ref = points.sel(dt_factor=1.0).drop_vars("dt_factor")
    out = combine_seeds(points)
    for name in ("timestep_ok", "timestep_max_z", "timestep_max_rel", "timestep_failed",
                 "timestep_verdict"):
        if name in check:
            out[name] = check[name].reindex_like(out[["mach", "eta0"]])
    trusted, every = _trusted_runs(ref, replicas)
    out = out.merge(replica_spread(trusted).reindex_like(out[["mach", "eta0"]]))
    out["replica_runs"] = every.reindex_like(out[["mach", "eta0"]]).fillna(0).astype(np.int64)
    run_vars = [v for v in points.data_vars if not set(EXTRA_DIMS) & set(points[v].dims)]
    for name in run_vars:
        out[f"run_{name}"] = points[name]
    describe_summary(out)
    for name in PROVENANCE_VARIABLES:
        out[f"run_{name}"].attrs["long_name"] = f"{name} of each run"
    keep = {k: v for k, v in points.attrs.items() if k in (*MODEL_ATTRS, "transient_criterion")}
    out.attrs = {"sph_kind": "summary", **keep,
                 "reference_dt_factor": 1.0, "timestep_dt_factor": check.attrs["dt_factor"],
                 "seeds_combined": ref.sizes["seed"],
                 **provenance_attrs(config, inputs=inputs,
                                    what="Summary of an SPH shear-viscosity campaign")}
    return out



def study_summary(points: list[xr.Dataset], over: str, config: dict, inputs=()) -> xr.Dataset:
    """Points of runs at several values of ``over`` (kappa, n_side or scheme; reference
    dt, one seed) over (``over``, mach, eta0): the viscosities with their errors, <rho>, the runs'
    flags (plateau, stationarity, energy balance, blow-up) and provenance."""
    if over not in STUDIES:
        raise ParameterError(f"over = {over!r}: a study varies one of {', '.join(STUDIES)}")
    study = STUDIES[over]
    names = [n for v in VISCOSITIES + ("rho_mean",) for n in (v, f"{v}_stderr")]
    names += [*GATE_FLAGS, "dt_within_run_limits", "tau_int_P_xy", "run_failed",
              *PROVENANCE_VARIABLES]
    rows = []
    for p in points:
        row = p[names].isel(dt_factor=0, seed=0, drop=True)
        rows.append(row.expand_dims({over: [study.value(p.attrs)]}))
    out = xr.combine_by_coords(rows, combine_attrs="drop")
    describe(out)
    out[over].attrs["long_name"] = study.long_name
    out.attrs = {"sph_kind": study.kind,
                 **{k: v for k, v in points[0].attrs.items()
                    if k in MODEL_ATTRS and k not in (*study.varying, "c_s")},
                 **provenance_attrs(config, inputs=inputs, what=study.what)}
    return out


def wave_summary(waves: list[xr.Dataset], inputs=()) -> xr.Dataset:
    """Decay fits of shear-wave runs over (mach, eta0): eta_eff = rho0 rate / k^2.

    The noise level of each amplitude is the rms of its out-of-phase (cosine)
    projection; :func:`sph.analysis.statistics.fit_decay` flags runs that ring or do not
    decay exponentially, and their eta_eff is kept but marked invalid.
    """
    rows = []
    for w in waves:
        a = w.attrs
        fit = analysis.fit_decay(w["time"].values, w["amplitude_sin"].values,
                                 noise=float(np.std(w["amplitude_cos"].values)))
        scale = float(a["rho0"]) / float(a["wave_number"]) ** 2
        rows.append((float(a["mach"]), float(a["eta0"]), fit.rate * scale,
                     fit.rate_stderr * scale, fit))
    machs = sorted({r[0] for r in rows})
    eta0s = sorted({r[1] for r in rows})
    shape = (len(machs), len(eta0s))
    out = {name: np.full(shape, np.nan) for name in ("eta_eff", "eta_eff_stderr", "fit_t_end")}
    flags = {name: np.zeros(shape, np.int8) for name in ("fit_valid", "oscillating")}
    reason = np.full(shape, "not run", dtype=object)
    for mach, eta0, eta, err, fit in rows:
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
