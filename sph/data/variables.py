"""The variables of a point file (``sph analyse``, one run) and of the campaign summary.

:data:`POINT` is the registry: one :class:`Variable` a quantity, saying everything the
stages need of it (dims, dtype, units, long name, whether a reader requires it, which
stage writes it, and how the summary combines it across seeds). The point writer
(:func:`point_dataset`), the attributes (:func:`describe`, :func:`describe_summary`), the
point's required variables (:func:`required`) and the summary's reductions
(:func:`sph.campaign.summary.combine_seeds`) all read it, so that a variable is added by
one entry and its computation. Units are the project's scales (:mod:`sph.data.contract`).
"""

from dataclasses import dataclass

import numpy as np
import xarray as xr

#: dimensions of a point file (one run) and of the per-run variables of a summary
RUN_DIMS = ("mach", "eta0", "dt_factor", "seed")
VISCOSITIES = ("eta_kin", "eta_pot", "eta_diss", "eta_total", "eta_energy")
#: quantities whose stationarity a point tests (``<name>_drift``, ``<name>_stationary``)
#: and those whose blocking error needs a plateau (``<name>_plateau``)
DRIFTING = ("eta_kin", "eta_pot", "eta_diss", "eta_total", "rho_mean", "accel_kurtosis",
            "velocity_kurtosis")
BLOCKED = ("eta_kin", "eta_pot", "eta_diss", "eta_total", "eta_energy", "rho_mean")
PROVENANCE_VARIABLES = ("git_commit", "code_sha256", "config_sha256")
#: verdict codes in files (CF flag_values and flag_meanings)
VERDICT_FLAGS = {"flag_values": np.array([-1, 0, 1], np.int8),
                 "flag_meanings": "disagrees undecided agrees"}
KURTOSIS_BLOCKS = 10  # jackknife blocks of the kurtosis error

#: which stage writes a point variable: ``sph analyse`` computes it from the series'
#: records, or ``sph shear`` records it in the series' attributes and the point copies it
ANALYSE, SHEAR = "analyse", "shear"

#: how the summary combines a point variable over the seeds of a (mach, eta0) at the
#: reference dt (:func:`sph.campaign.summary.combine_seeds`)
MEAN_STDERR = "mean with stderr"  # mean; error sqrt(sum se^2) / seeds (independent replicas)
MEAN = "mean"
WORST = "worst"  # the least over seeds: a flag (1 good) is good only if every seed's is
WORST_AT_ANY_DT = "worst at any dt"  # the least over seeds and time steps
MAX = "max"  # the largest over seeds (the latest cut, the worst ratio, any blow-up)
SUM = "sum"
POOLED = "pdf pooled by samples"  # mean and error weighted by the variable ``weights``
PER_RUN = "per run only"  # only as run_<name> over (mach, eta0, dt_factor, seed)
REDUCTIONS = (MEAN_STDERR, MEAN, WORST, WORST_AT_ANY_DT, MAX, SUM, POOLED, PER_RUN)
#: the extra dimensions a point variable may have, besides :data:`RUN_DIMS`
EXTRA_DIMS = ("a_bin", "y_slab", "r_bin")

VISCOSITY_UNITS = "mass length-1 time-1"
BLOCKING = "Flyvbjerg-Petersen blocking after the transient cut"
JACKKNIFE = f"jackknife over up to {KURTOSIS_BLOCKS} blocks of sample times"


@dataclass(frozen=True)
class Variable:
    """One quantity of a point file.

    ``stderr``: it comes with ``<name>_stderr`` of the same dims (long name "... (standard
    error)", the same units, ``method`` saying how the error is estimated). ``dim``: an
    extra dimension (:data:`EXTRA_DIMS`), else a scalar per run. ``flags``: a verdict code
    (:data:`VERDICT_FLAGS`). ``across_seeds``: one of :data:`REDUCTIONS`; ``weights``: the
    variable that weights a :data:`POOLED` one. ``summary_name`` and ``summary_long_name``:
    where the summary's combined variable is named or described otherwise than the point's.
    """

    name: str
    long_name: str | None = None
    dtype: type = np.float64
    units: str | None = None
    stderr: bool = False
    method: str | None = None
    dim: str | None = None
    flags: bool = False
    required: bool = False
    stage: str = ANALYSE
    across_seeds: str = PER_RUN
    weights: str | None = None
    summary_name: str | None = None
    summary_long_name: str | None = None

    @property
    def names(self) -> tuple[str, ...]:
        """The file variables of the quantity: itself, and its standard error if it has one."""
        return (self.name, f"{self.name}_stderr") if self.stderr else (self.name,)

    @property
    def in_summary(self) -> str:
        """The name of the quantity combined over seeds in the summary."""
        return self.summary_name or self.name

    @property
    def dims(self) -> tuple[str, ...]:
        return (*RUN_DIMS, self.dim) if self.dim else RUN_DIMS

    def attributes(self) -> dict[str, dict]:
        """File variable -> its attributes in a point file."""
        attrs = {name: {} for name in self.names}
        if self.flags:
            attrs[self.name].update(VERDICT_FLAGS)
        if self.long_name is not None:
            attrs[self.name]["long_name"] = self.long_name
            if self.stderr:
                attrs[f"{self.name}_stderr"]["long_name"] = self.long_name + " (standard error)"
        if self.units is not None:
            for name in self.names:
                attrs[name]["units"] = self.units
        if self.method is not None:
            attrs[f"{self.name}_stderr"]["method"] = self.method
        return attrs

    def summary_attributes(self) -> dict[str, dict]:
        """Summary variable -> its attributes: the point's, but for :attr:`summary_name`
        and :attr:`summary_long_name` (which the standard error does not take)."""
        attrs = self.attributes()
        if self.summary_long_name is not None:
            attrs[self.name]["long_name"] = self.summary_long_name
        return {self.in_summary + name.removeprefix(self.name): value
                for name, value in attrs.items()}


def _viscosity(name: str, long_name: str) -> Variable:
    return Variable(name, long_name, units=VISCOSITY_UNITS, stderr=True, method=BLOCKING,
                    required=True, across_seeds=MEAN_STDERR)


def _units_of(quantity: str) -> str | None:
    """The units attribute of a quantity's drift and of its flags: a viscosity's for a
    viscosity (its flags carry them too, as the point files always have), else none."""
    return VISCOSITY_UNITS if quantity.startswith("eta") else None


def _plateau(quantity: str) -> Variable:
    return Variable(f"{quantity}_plateau",
                    f"1 if blocking found a plateau for {quantity} (else its error is a lower "
                    "bound: the run is too short)",
                    dtype=np.int8, units=_units_of(quantity), required=True, across_seeds=WORST)


def _drift(quantity: str) -> tuple[Variable, Variable]:
    units = _units_of(quantity)
    return (Variable(f"{quantity}_drift",
                     f"{quantity} of the second half of the kept window less that of the first",
                     units=units, stderr=True, required=True, across_seeds=MEAN_STDERR),
            Variable(f"{quantity}_stationary",
                     f"{quantity} stationary: its drift within its margin (1 stationary, 0 "
                     "undecided, -1 drifts)",
                     dtype=np.int8, units=units, flags=True, required=True, across_seeds=WORST))


def _provenance(name: str) -> Variable:
    return Variable(name, dtype=object, stage=SHEAR)


#: the point file's variables, in the order of the file
POINT = (
    _viscosity("eta_kin", "kinetic viscosity -<P_xy_kin>/shear_rate"),
    _viscosity("eta_pot", "potential (conservative) viscosity -<P_xy_pot>/shear_rate"),
    _viscosity("eta_diss", "dissipative viscosity -<P_xy_diss>/shear_rate"),
    _viscosity("eta_total", "total viscosity -<P_xy>/shear_rate"),
    _viscosity("eta_energy", "energy-balance viscosity <D>/(shear_rate^2 L^2)"),
    Variable("rho_mean", "mean SPH density", stderr=True, method=BLOCKING, required=True,
             across_seeds=MEAN_STDERR),
    Variable("profile_shear_ratio", "slope of the mean profile <v_x>(y) over the imposed "
             "shear rate", stderr=True, across_seeds=MEAN_STDERR),
    Variable("tau_int_P_xy", "integrated autocorrelation time of the total P_xy after the "
             "cut [time]", across_seeds=MEAN),
    Variable("dt_within_run_limits", "1 if dt stayed below the force, flow and friction "
             "limits met in the run", dtype=np.int8, stage=SHEAR,
             across_seeds=WORST_AT_ANY_DT),
    *(_plateau(q) for q in BLOCKED),
    *(v for q in DRIFTING for v in _drift(q)),
    Variable("stationary", "1 if no viscosity drifts beyond its margin (no <name>_stationary "
             "is -1)", dtype=np.int8, required=True, across_seeds=WORST),
    Variable("kinetic_energy_rate", "d<K>/dt of the peculiar kinetic energy over the kept "
             "window, from its halves (0 in a steady state) [mass length2 time-3]",
             stderr=True, required=True, across_seeds=MEAN_STDERR),
    Variable("accel_largest", "mean over sample times of the largest |a_x| among the "
             "particles [length time-2]", stderr=True, required=True,
             across_seeds=MEAN_STDERR),
    Variable("accel_rho_correlation", "Spearman correlation of |a| with rho over the "
             "particles of a snapshot, mean over the snapshots after the sample cut",
             stderr=True, required=True, across_seeds=MEAN_STDERR),
    Variable("accel_vorticity_correlation", "Spearman correlation of |a| with |vorticity| "
             "over the particles of a snapshot, mean over the snapshots", stderr=True,
             required=True, across_seeds=MEAN_STDERR),
    Variable("drift_max_z", "largest |second-half minus first-half mean| over its standard "
             "error, over eta_kin, eta_pot, eta_diss, eta_total"),
    Variable("drift_max_rel", "largest |second-half minus first-half mean| over |eta_total|",
             across_seeds=MAX),
    Variable("energy_balance_ok", "equivalence of eta_energy and eta_total within "
             "eta_total's margin (1 holds, 0 undecided, -1 broken)", dtype=np.int8,
             flags=True, required=True, across_seeds=WORST),
    Variable("dissipation_burst_ratio", "largest record of the dissipation rate over its "
             "median, after the cut (bursts: above 10)", across_seeds=MAX),
    Variable("eta_total_block_size", dtype=np.int64),
    Variable("accel_kurtosis", "kurtosis <a^4>/<a^2>^2 of a_x about its mean (Gaussian 3)",
             stderr=True, method=JACKKNIFE, required=True, across_seeds=MEAN_STDERR),
    Variable("velocity_kurtosis", "kurtosis of the peculiar velocity c_x about its mean "
             "(Gaussian 3)", stderr=True, method=JACKKNIFE, across_seeds=MEAN_STDERR),
    Variable("accel_kurtosis_within", "kurtosis of a_x within a sample time, <m4>/<m2^2> "
             "over the times (accel_kurtosis = within x across)", across_seeds=MEAN),
    Variable("accel_kurtosis_across", "spread of the a_x variance across sample times, "
             "<m2^2>/<m2>^2 (1: a steady variance)", across_seeds=MEAN),
    Variable("accel_samples", dtype=np.int64, across_seeds=SUM),
    Variable("sample_cut_time", "time after which the samples of all particles (a_x, c_x, "
             "pair counts) are kept: the transient cut, or later by MSER on the mean square "
             "a_x", across_seeds=MAX),
    Variable("rdf", "radial distribution function g(r) after the sample cut", stderr=True,
             dim="r_bin", across_seeds=MEAN_STDERR),
    Variable("profile_rms_deviation", "rms over slabs of <v_x>(y) - shear_rate (y - L/2), "
             "over V0 = shear_rate L / 2", across_seeds=MEAN),
    Variable("profile_rms_noise", "rms over slabs of the standard error of the profile, "
             "over V0 (the rms deviation that noise alone gives)", across_seeds=MEAN),
    Variable("profile_deviation", "<v_x>(y) - shear_rate (y - L/2) per slab, over V0 = "
             "shear_rate L / 2", stderr=True, dim="y_slab", across_seeds=MEAN_STDERR),
    Variable("accel_pdf", stderr=True, dim="a_bin", across_seeds=POOLED,
             weights="accel_samples",
             summary_long_name="PDF of a_x / sigma after the transient cut"),
    Variable("transient_cut_index", "index of the first record kept", dtype=np.int64),
    Variable("transient_cut_time", "time of the transient cut (end of the last discarded "
             "record)", across_seeds=MAX,
             summary_long_name="time of the transient cut (end of the last discarded "
             "record) (latest over seeds)"),
    Variable("transient_cut_step", "step of the transient cut", dtype=np.int64,
             across_seeds=MAX),
    Variable("records_kept", dtype=np.int64),
    Variable("dt", stage=SHEAR),
    Variable("steps_run", "time steps the run made (at most its steps: a run that a test "
             "stops early)", dtype=np.int64, required=True, stage=SHEAR),
    Variable("stop_reason", "why the run stopped: steps (its length), or the test that "
             "stopped it", dtype=object, required=True, stage=SHEAR),
    Variable("wall_seconds", stage=SHEAR),
    *(_provenance(name) for name in PROVENANCE_VARIABLES),
    Variable("git_dirty", dtype=np.int8, stage=SHEAR),
    Variable("dt_source", dtype=object, stage=SHEAR),
    Variable("run_failed", "1 if the run blew up (its values come from the records before "
             "the failure)", dtype=np.int8, required=True, stage=SHEAR, across_seeds=MAX,
             summary_name="failed",
             summary_long_name="1 if a run at the reference dt blew up: its values are not "
             "to be used"),
    Variable("failure", "diagnosis of the blow-up (empty: none)", dtype=object, stage=SHEAR),
)

#: the summary's own variables, beside the combined point variables: long names
SUMMARY_ONLY = {
    "replica_count": "runs at the reference dt (seeds: independent relaxations) at the point "
                     "that enter the replica spread (none that blew up, broke its energy "
                     "balance or drifts)",
    "replica_runs": "runs at the reference dt (seeds) at the point, trusted or not",
}
#: the replica spread of each viscosity (``<name><suffix>``): what precedes the name
REPLICA_SPREAD = {"_replica_sd": "standard deviation across replicas of ",
                  "_run_stderr": "rms of the replicas' blocking errors of "}


def required(registry=POINT) -> tuple[str, ...]:
    """The variables a reader of a point file requires."""
    return tuple(v.name for v in registry if v.required)


def point_dataset(values: dict, coords: dict, registry=POINT) -> xr.Dataset:
    """The point file of one run from ``values`` (file variable -> scalar, or 1-D array
    along the variable's extra dim), each on a grid of one (mach, eta0, dt_factor, seed)
    with the registry's dtype and attributes. A name the registry lacks, or a registered
    one missing from ``values``, is a programming error (ValueError)."""
    names = [name for v in registry for name in v.names]
    unknown = sorted(set(values) - set(names))
    missing = [name for name in names if name not in values]
    if unknown or missing:
        raise ValueError(f"point variables not in the registry: {unknown}; registered but "
                         f"not computed: {missing}")
    data = {}
    for variable in registry:
        for name, attrs in variable.attributes().items():
            value = np.asarray(values[name], dtype=variable.dtype)
            if value.ndim != (1 if variable.dim else 0):
                raise ValueError(f"point variable {name}: a value of shape {value.shape} for "
                                 f"dims {variable.dims}")
            data[name] = (variable.dims, value.reshape((1,) * len(RUN_DIMS) + value.shape),
                          attrs)
    return xr.Dataset(data, coords=coords)


def describe(ds: xr.Dataset, registry=POINT) -> None:
    """Set the point attributes of the registered variables ``ds`` has (a point file, or a
    study summary, which keeps the points' variables)."""
    for variable in registry:
        _set(ds, variable.attributes())


def describe_summary(ds: xr.Dataset, registry=POINT) -> None:
    """Set the attributes of a campaign summary's variables: the combined point variables
    and the summary's own (replica counts and spreads)."""
    for variable in registry:
        if variable.across_seeds != PER_RUN:
            _set(ds, variable.summary_attributes())
    _set(ds, {name: {"long_name": text} for name, text in SUMMARY_ONLY.items()})
    _set(ds, {name + suffix: {"long_name": text + name, "units": VISCOSITY_UNITS}
              for name in VISCOSITIES for suffix, text in REPLICA_SPREAD.items()})


def _set(ds: xr.Dataset, attributes: dict[str, dict]) -> None:
    for name, attrs in attributes.items():
        if name in ds:
            ds[name].attrs.update(attrs)
