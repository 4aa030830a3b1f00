"""One sheared run analysed: a series file -> a small *point* dataset.

The point has dimensions (mach, eta0, dt_factor, seed) of length one: the
viscosities eta_kin, eta_pot, eta_diss, eta_total (eta = -<P_xy>/shear_rate) and
the energy-balance viscosity eta_energy = <D> / (shear_rate^2 L^D), each with a
blocking standard error; <rho>; the kurtosis and unit-variance PDF of a_x; g(r); the
mean velocity profile <v_x>(y) against the imposed one.

Transient criterion: :func:`sph.analysis.statistics.equilibration_cut` (Chodera
2016, the cut that maximises the number of uncorrelated samples kept) applied to
the total shear stress P_xy_kin + P_xy_pot + P_xy_diss; every observable of the
run (stress parts, dissipation, density) is cut at the same time. The samples of
all particles (a_x, c_x, pair counts) are cut later if their own transient is longer:
at the marginal standard error rule (:func:`sph.analysis.statistics.mser_cut`) on the
mean square a_x of each sample time. After the switch-on of the shear the a_x variance
decays for a few strain units while the stress has settled; pooled, that mixture of
widths reads as a kurtosis of 6-21 at Ma 0.1 where every single time is Gaussian.
"""

import math
from typing import NamedTuple

import numpy as np
import xarray as xr

from ..data.contract import COMPONENTS, MODEL_ATTRS, MODEL_DEFAULTS, RDF_BINS
from ..data.variables import (BLOCKED, DRIFTING, KURTOSIS_BLOCKS, PROVENANCE_VARIABLES,
                              point_dataset)
from ..errors import ParameterError, positive_int
from . import statistics as analysis
from .fields import accel_correlations
from .verdict import CODE, DISAGREES, MARGINS, equivalent

#: dissipation bursts: the largest record of D over its median above this (clean runs
#: measured 1.02-1.42; unstable time steps at Ma 3 reached 72, 151 and 1500)
BURST_RATIO = 10.0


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
    # block b holds the sample times of index [b size / n_blocks, (b + 1) size / n_blocks)
    first_times = unique[(np.arange(1, n_blocks) * unique.size + n_blocks - 1) // n_blocks]
    block = np.searchsorted(first_times, times, side="right")
    leave_out = analysis.kurtosis_without_each(samples, block, n_blocks)
    error = math.sqrt((n_blocks - 1) / n_blocks * np.sum((leave_out - leave_out.mean()) ** 2))
    return value, error


def _kurtosis_drift(samples: np.ndarray, times: np.ndarray) -> tuple[float, float]:
    """Kurtosis of the later half of the sample times less that of the earlier half, and
    its error (jackknife errors of the halves, independent)."""
    unique = np.unique(times)
    later = times > unique[unique.size // 2 - 1] if unique.size >= 4 else None
    if later is None:
        return float("nan"), float("nan")
    (k1, e1), (k2, e2) = (_kurtosis_with_error(samples[m], times[m]) for m in (~later, later))
    return k2 - k1, float(np.hypot(e1, e2))


def _heating_rate(energy: np.ndarray, time: np.ndarray) -> tuple[float, float]:
    """d<K>/dt over the kept window [mass length2 time-3], from the difference of its
    halves over half its length (0 in a steady state), and its error."""
    if time.size < 4:
        return float("nan"), float("nan")
    difference, error = analysis.half_difference(energy)
    half = 0.5 * (time[-1] - time[0])
    return difference / half, error / half


def _largest_per_time(samples: np.ndarray, times: np.ndarray) -> analysis.BlockAverage:
    """The mean over sample times of the largest |a_x| among the particles at each time
    [length time-2] (Fig. 4's "maximal magnitudes"), with its blocking error."""
    if samples.size == 0:
        return analysis.BlockAverage(float("nan"), float("nan"), 1, 0, False)
    unique, index = np.unique(times, return_inverse=True)
    largest = np.zeros(unique.size)
    np.maximum.at(largest, index, np.abs(samples))
    return analysis.block_average(largest)


def _sample_cut_time(accel: np.ndarray, times: np.ndarray, cut_time: float) -> float:
    """Time after which the samples of all particles are kept: the stress cut, or later
    where the mean square a_x of the sample times has a longer transient (MSER)."""
    unique, index = np.unique(times, return_inverse=True)
    later = unique > cut_time * (1 + 1e-12)
    if later.sum() < 4:
        return cut_time
    mean_square = np.bincount(index, accel**2, unique.size) / np.bincount(index, None, unique.size)
    start = np.flatnonzero(later)[0]
    first = start + analysis.mser_cut(mean_square[later])
    return cut_time if first == start else float(unique[first - 1])


def _rdf(series: xr.Dataset, cut_time: float) -> tuple[np.ndarray, np.ndarray]:
    """g(r) over the pair-count samples after ``cut_time`` (NaN if there are none)."""
    kept = series["rdf_time"].values > cut_time * (1 + 1e-12)
    if not kept.any():
        return np.full(RDF_BINS, np.nan), np.full(RDF_BINS, np.nan)
    a = series.attrs
    dimension = int(a.get("dimension", MODEL_DEFAULTS["dimension"]))
    return analysis.radial_distribution(series["pair_count"].values[kept], float(a["h"]),
                                        int(a["n_particles"]), float(a["box_length"]) ** dimension,
                                        dimension)


#: fewest and most bins of the a_x PDF (also the config schema's bounds of
#: analysis.pdf_bins: 2**31 bins took all of a machine's memory), and the narrowest span
#: in standard deviations (a span of 1e-300 leaves every sample outside: an all-zero PDF)
MIN_PDF_BINS, MAX_PDF_BINS = 5, 10_000
MIN_PDF_SPAN = 1.0


def pdf_settings(bins, span, names: dict | None = None) -> tuple[int, float]:
    """The a_x PDF's ``bins`` and ``span`` (standard deviations), checked; a refusal names
    each as ``names`` does (the config check's keys), else as the argument."""
    label = lambda name: (names or {}).get(name, name)
    bins = positive_int(label("bins"), bins, minimum=MIN_PDF_BINS)
    if bins > MAX_PDF_BINS:
        raise ParameterError(f"{label('bins')} = {bins} is not allowed: at most {MAX_PDF_BINS}")
    if not (isinstance(span, int | float | np.floating) and math.isfinite(span)
            and span >= MIN_PDF_SPAN):
        raise ParameterError(f"{label('span')} = {span!r} is not allowed: a number of standard "
                             f"deviations >= {MIN_PDF_SPAN:g}")
    return bins, float(span)


class KeptWindow(NamedTuple):
    """The viscosities of a series after its transient: the total P_xy, the records cut,
    eta_kin, eta_pot, eta_diss and eta_total (blocking averages), each one's drift
    (half_difference: second half less first, and its error), |eta_total|, and whether
    none drifts beyond its margin (decided, :func:`_drift_verdict` -1)."""

    total: np.ndarray
    cut: int
    eta: dict
    drifts: dict
    scale: float
    stationary: bool


def _drift_verdict(name: str, drift: tuple[float, float], size: float, attrs) -> int:
    """The stationarity code of ``name``: its drift against its margin."""
    margin = MARGINS[name].of(size, float(attrs["eta0"]), float(attrs["rho0"]))
    return equivalent(drift[0], drift[1], margin).code


def viscosities(series: xr.Dataset) -> KeptWindow:
    """The transient cut, viscosities and stationarity of a series, as
    :func:`analyse_run` reports them (and :mod:`sph.analysis.precision` tests them)."""
    shear_rate = float(series.attrs["shear_rate"])
    total = sum(series[f"P_xy_{c}"].values for c in COMPONENTS)
    cut = analysis.equilibration_cut(total)
    parts = {c: series[f"P_xy_{c}"].values[cut:] for c in COMPONENTS}
    parts["total"] = total[cut:]
    eta = {f"eta_{c}": analysis.viscosity(values, shear_rate) for c, values in parts.items()}
    drifts = {f"eta_{c}": analysis.half_difference(-values / shear_rate)
              for c, values in parts.items()}
    scale = abs(eta["eta_total"].mean)
    return KeptWindow(total, cut, eta, drifts, scale, all(
        _drift_verdict(n, d, eta[n].mean, series.attrs) != CODE[DISAGREES]
        for n, d in drifts.items()))


def analyse_run(series: xr.Dataset, bins: int = 81, span: float = 10.0) -> xr.Dataset:
    """Viscosities, density and acceleration statistics of one sheared run: the point
    file of :func:`measurements`, its variables as :data:`sph.data.variables.POINT` says.

    A run that blew up (``status`` failed: the partial series that ``sph shear
    --on-failure record`` keeps) is analysed over what it recorded and marked
    ``run_failed`` = 1 with its diagnosis in ``failure``; the summary, the
    figures and the findings then mark the point failed instead of using it.
    """
    bins, span = pdf_settings(bins, span)
    point = point_dataset(measurements(series, bins, span), _coordinates(series, bins, span))
    attrs = series.attrs
    model = {k: (attrs[k].item() if hasattr(attrs[k], "item") else attrs[k]) if k in attrs
             else MODEL_DEFAULTS[k] for k in MODEL_ATTRS}
    point.attrs = {"sph_kind": "point", **model,
                   "transient_criterion": "sph.analysis.statistics.equilibration_cut on "
                                          "P_xy_kin + P_xy_pot + P_xy_diss (max effective "
                                          "samples, Chodera 2016)"}
    return point


def _coordinates(series: xr.Dataset, bins: int, span: float) -> dict:
    """The point's run coordinates (one value each) and its bins: a_x / sigma (the bin
    centres of :func:`sph.analysis.statistics.scaled_pdf`), y / L of the slabs, r / dx."""
    attrs = series.attrs
    edges = np.histogram_bin_edges(np.zeros(1), bins=bins, range=(-span, span))
    return {"mach": [float(attrs["mach"])], "eta0": [float(attrs["eta0"])],
            "dt_factor": [float(attrs["dt_factor"])], "seed": [int(attrs["seed"])],
            "a_bin": ("a_bin", 0.5 * (edges[:-1] + edges[1:]),
                      {"long_name": "a_x / sigma(a_x), bin centre"}),
            "y_slab": ("y_slab", series["y_slab"].values / float(attrs["box_length"]),
                       {"long_name": "y / L of the slab centre"}),
            "r_bin": ("r_bin", series["r_bin"].values / float(attrs["spacing"]),
                      {"long_name": "r / dx of the bin centre (dx = L / n_side)"})}


def measurements(series: xr.Dataset, bins: int, span: float) -> dict:
    """Every variable of the point file of ``series``: name -> scalar, or array along its bins.

    The transient is cut by :func:`sph.analysis.statistics.equilibration_cut` on the
    total P_xy; records from the cut on, and acceleration samples taken after
    the end of the last discarded record window, are used. Standard errors
    come from blocking (:func:`sph.analysis.statistics.block_average`). The PDF of a_x is
    scaled to unit variance (:func:`sph.analysis.statistics.scaled_pdf`, ``bins`` bins
    over +-``span`` standard deviations).
    """
    attrs = series.attrs
    shear_rate = float(attrs["shear_rate"])
    box_length = float(attrs["box_length"])
    volume = box_length ** int(attrs.get("dimension", MODEL_DEFAULTS["dimension"]))
    window = viscosities(series)
    total, cut, drifts, scale = window.total, window.cut, window.drifts, window.scale
    time = series["time"].values
    cut_time = float(time[cut - 1]) if cut > 0 else 0.0
    kept = slice(cut, None)
    averages = dict(window.eta)
    averages["eta_energy"] = analysis.block_average(
        series["dissipation"].values[kept] / (shear_rate**2 * volume))
    averages["rho_mean"] = analysis.block_average(series["rho_mean"].values[kept])
    profile = analysis.velocity_profile(series["vx_deviation"].values[kept],
                                        series["y_slab"].values, shear_rate, box_length)
    averages["profile_shear_ratio"] = profile.shear_ratio
    drift_z = max(abs(d) / e if e > 0 else (0.0 if d == 0 else np.inf) for d, e in drifts.values())
    drift_rel = max(abs(d) for d, _ in drifts.values()) / scale if scale > 0 else np.inf
    drifts = dict(drifts)
    drifts["rho_mean"] = analysis.half_difference(series["rho_mean"].values[kept])
    # the energy balance: eta_energy against eta_total, within eta_total's margin
    balance = equivalent(averages["eta_energy"].mean - averages["eta_total"].mean,
                         np.hypot(averages["eta_energy"].stderr, averages["eta_total"].stderr),
                         MARGINS["eta_total"].of(scale, float(attrs["eta0"]), float(attrs["rho0"])))
    heating = _heating_rate(series["kinetic_energy"].values[kept], time[kept])
    dissipation = series["dissipation"].values[kept]
    median = float(np.median(dissipation))
    burst_ratio = float(dissipation.max() / median) if median > 0 else np.inf

    accel = series["accel_x"].values.astype(float)
    accel_time = series["sample_time"].values
    sample_cut_time = _sample_cut_time(accel, accel_time, cut_time)
    after = accel_time > sample_cut_time * (1 + 1e-12)
    kurt_within = kurt_across = float("nan")
    velocity = series["velocity_x"].values.astype(float)
    largest = _largest_per_time(accel[after], accel_time[after])
    if after.sum() >= 2 * bins:
        kurt, kurt_err = _kurtosis_with_error(accel[after], accel_time[after])
        v_kurt, v_kurt_err = _kurtosis_with_error(velocity[after], accel_time[after])
        drifts["accel_kurtosis"] = _kurtosis_drift(accel[after], accel_time[after])
        drifts["velocity_kurtosis"] = _kurtosis_drift(velocity[after], accel_time[after])
        _, pdf, pdf_err = analysis.scaled_pdf(accel[after], bins=bins, span=span)
        per_time = np.unique(accel_time[after], return_counts=True)[1]
        if np.all(per_time == per_time[0]):  # the samples of one time are one row
            kurt_within, kurt_across = analysis.kurtosis_factors(
                accel[after].reshape(-1, per_time[0]))
    else:  # too few samples to say anything: NaN, never a made-up number
        kurt = kurt_err = v_kurt = v_kurt_err = float("nan")
        drifts["accel_kurtosis"] = drifts["velocity_kurtosis"] = (float("nan"), float("nan"))
        pdf = pdf_err = np.full(bins, np.nan)

    values = {}
    for name, result in averages.items():
        values[name], values[f"{name}_stderr"] = result.mean, result.stderr
    record_time = float(attrs["sample_every"]) * float(attrs["dt"])
    values["tau_int_P_xy"] = (analysis.integrated_autocorrelation_time(total[kept]) * record_time
                              if time.size - cut > 1 else float("nan"))
    sizes = {"accel_kurtosis": kurt, "velocity_kurtosis": v_kurt,
             **{name: averages[name].mean for name in BLOCKED}}
    for name in BLOCKED:
        values[f"{name}_plateau"] = int(averages[name].plateau)
    for name in DRIFTING:
        values[f"{name}_drift"], values[f"{name}_drift_stderr"] = drifts[name]
        values[f"{name}_stationary"] = _drift_verdict(name, drifts[name], sizes[name], attrs)
    values["stationary"] = int(window.stationary)
    values["kinetic_energy_rate"], values["kinetic_energy_rate_stderr"] = heating
    values["accel_largest"], values["accel_largest_stderr"] = largest.mean, largest.stderr
    for name, (mean, error) in accel_correlations(series, sample_cut_time).items():
        values[name], values[f"{name}_stderr"] = mean, error
    values["drift_max_z"] = drift_z
    values["drift_max_rel"] = drift_rel
    values["energy_balance_ok"] = balance.code
    values["dissipation_burst_ratio"] = burst_ratio
    values["eta_total_block_size"] = averages["eta_total"].block_size
    values["accel_kurtosis"], values["accel_kurtosis_stderr"] = kurt, kurt_err
    values["velocity_kurtosis"], values["velocity_kurtosis_stderr"] = v_kurt, v_kurt_err
    values["accel_kurtosis_within"] = kurt_within
    values["accel_kurtosis_across"] = kurt_across
    values["accel_samples"] = int(after.sum())
    values["sample_cut_time"] = sample_cut_time
    values["rdf"], values["rdf_stderr"] = _rdf(series, sample_cut_time)
    values["profile_rms_deviation"] = profile.rms
    values["profile_rms_noise"] = profile.rms_noise
    values["profile_deviation"], values["profile_deviation_stderr"] = profile.mean, profile.stderr
    values["accel_pdf"], values["accel_pdf_stderr"] = pdf, pdf_err
    values["transient_cut_index"] = cut
    values["transient_cut_time"] = cut_time
    values["transient_cut_step"] = int(series["step"].values[cut - 1]) if cut else 0
    values["records_kept"] = time.size - cut
    return values | recorded_by_the_run(attrs)


def recorded_by_the_run(attrs) -> dict:
    """The point variables that the run recorded in its series' attributes (stage shear of
    :data:`sph.data.variables.POINT`); -1, "unknown" or the like where a series has none."""
    failed = attrs.get("status") == "failed"
    return {"dt_within_run_limits": int(attrs.get("dt_within_run_limits", -1)),
            "dt": float(attrs["dt"]),
            "steps_run": int(attrs.get("steps_run", attrs["steps"])),
            "stop_reason": str(attrs.get("stop_reason", "steps")),
            "wall_seconds": float(attrs.get("wall_seconds", np.nan)),
            **{name: str(attrs.get(name, "unknown")) for name in PROVENANCE_VARIABLES},
            "git_dirty": int(attrs.get("git_dirty", -1)),
            "dt_source": str(attrs.get("dt_source", "unknown")),
            "run_failed": int(failed),
            "failure": str(attrs.get("failure", "")) if failed else ""}
