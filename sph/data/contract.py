"""The data contract between the stages: every kind of file, its variables and attributes.

Each file names its kind in the ``sph_kind`` attribute. Readers check it
(:func:`sph.data.netcdf.read_dataset`) against :data:`REQUIRED`; writers take
the names, units and long names from here, so that a variable is added in one
place. Units are in the project's scales: the box length L, the density rho0 and
the inverse shear rate (mass = rho0 L^2).

Kinds: state (``sph relax``), series (``sph shear``), checkpoint, point (``sph
analyse``), timestep_check, summary (``sph summarize``), resolution_summary,
size_summary and scheme_summary (``sph study-summary``, :data:`STUDIES`), wave (``sph
wave``), wave_summary.
"""

from collections import namedtuple

import numpy as np
import xarray as xr


def format_value(value: float) -> str:
    """Canonical text of a grid value in paths and wildcards: 1e-05, 0.0003, 0.1, 3."""
    return f"{float(value):g}"


#: parts of the shear stress, Eq. (7): P_xy_<part> in a series, eta_<part> in a point
COMPONENTS = ("kin", "pot", "diss")
VISCOSITIES = ("eta_kin", "eta_pot", "eta_diss", "eta_total", "eta_energy")
#: quantities whose stationarity a point tests (``<name>_drift``, ``<name>_stationary``)
#: and those whose blocking error needs a plateau (``<name>_plateau``)
DRIFTING = ("eta_kin", "eta_pot", "eta_diss", "eta_total", "rho_mean", "accel_kurtosis",
            "velocity_kurtosis")
BLOCKED = ("eta_kin", "eta_pot", "eta_diss", "eta_total", "eta_energy", "rho_mean")
#: verdict codes in files (CF flag_values and flag_meanings)
VERDICT_FLAGS = {"flag_values": np.array([-1, 0, 1], np.int8),
                 "flag_meanings": "disagrees undecided agrees"}
#: dimensions of a point file (one run) and of the per-run variables of a summary
RUN_DIMS = ("mach", "eta0", "dt_factor", "seed")
PROVENANCE_VARIABLES = ("git_commit", "code_sha256", "config_sha256")
#: model and run attributes a point and a summary carry over from their series
MODEL_ATTRS = ("n_side", "n_particles", "kappa", "kernel", "viscous_force", "density", "gamma",
               "h", "c_s", "rho0", "box_length", "shear_rate", "steps", "sample_every", "accel_every")
#: attributes of a state that fix the model a run from it must have
STATE_MODEL = ("n_side", "kappa", "kernel", "viscous_force", "density", "mach", "gamma",
               "rho0", "box_length")

#: series variables along ``time`` (window means): long name and units
SERIES_VARIABLES = {
    "P_xy_kin": ("kinetic part of P_xy, m sum c_x c_y / V", "mass time-2"),
    "P_xy_pot": ("potential (conservative) part of P_xy, sum F_x^cons y_ij / V", "mass time-2"),
    "P_xy_diss": ("dissipative part of P_xy, sum F_x^diss y_ij / V (Eq. A5 ordering)",
                  "mass time-2"),
    "P_xy_diss_transposed": ("dissipative virial in the other ordering, sum x_ij F_y^diss / V",
                             "mass time-2"),
    "pressure": ("mean normal stress (P_xx + P_yy)/2, all parts", "mass time-2"),
    "rho_mean": ("mean SPH density m <d_i>", "mass length-2"),
    "kinetic_energy": ("peculiar kinetic energy sum m c^2 / 2", "mass length2 time-2"),
    "dissipation": ("dissipation rate D = -sum v_ij . F_ij^diss", "mass length2 time-3"),
}
#: the particle state at the end of a complete series (``final_<name>``, dim particle, by
#: label; lab-frame velocities), with its time in the attribute ``final_time``: where a
#: run continues (``sph shear --continue-from``)
FINAL_STATE = ("x", "y", "vx", "vy")
#: fields of a snapshot (``snapshot_<field>``, dims snapshot, particle)
SNAPSHOT_FIELDS = ("x", "y", "cx", "cy", "ax", "ay", "rho")
#: bins of g(r) over [0, h]: pair distances inside the kernel support, every accel_every
#: steps (``pair_count``; h / 30 = dx / 10 at kappa = 3)
RDF_BINS = 30
#: slabs in y of the mean velocity profile ``vx_deviation`` (64 particles each at N = 32^2)
PROFILE_BINS = 16

#: variables a file of each kind must have; checked on every read
REQUIRED = {
    "state": ("x", "y", "vx", "vy"),
    "series": (*SERIES_VARIABLES, "step", "accel_x", "velocity_x", "sample_time", "vx_deviation",
               "pair_count"),
    "point": (*VISCOSITIES, "rho_mean", "accel_kurtosis", "run_failed", "energy_balance_ok",
              "stationary", "steps_run", "stop_reason", "kinetic_energy_rate",
              "accel_largest", "accel_rho_correlation", "accel_vorticity_correlation",
              *(f"{q}_{v}" for q in DRIFTING for v in ("drift", "stationary")),
              *(f"{q}_plateau" for q in BLOCKED)),
    "summary": (*VISCOSITIES, "rho_mean", "accel_kurtosis", "failed", "timestep_ok"),
    "timestep_check": ("timestep_ok", "timestep_max_z", "timestep_failed", "timestep_z"),
    "resolution_summary": (*VISCOSITIES, "rho_mean"),
    "size_summary": (*VISCOSITIES, "rho_mean"),
    "scheme_summary": (*VISCOSITIES, "rho_mean"),
    "wave": ("amplitude_sin", "amplitude_cos"),
    "wave_summary": ("eta_eff", "eta_eff_stderr", "fit_valid"),
}

def scheme_name(kernel: str, viscous_force: str, density: str) -> str:
    """An SPH scheme's name in the scheme study and its figure: kernel/viscous force/density."""
    return f"{kernel}/{viscous_force}/{density}"


def _attribute(name: str):
    return lambda attrs: np.asarray(attrs[name]).item()


#: the studies beyond the main grid, by the dimension each varies; ``value`` gives a
#: run's value of it from the run's attributes
Study = namedtuple("Study", "kind varying long_name label what value")
STUDIES = {
    "kappa": Study(kind="resolution_summary", varying=("kappa", "h"),
                   long_name="kernel support over particle spacing, h / dx",
                   label="kappa = h/dx", what="Resolution study: viscosities against kappa",
                   value=_attribute("kappa")),
    "n_side": Study(kind="size_summary", varying=("n_side", "n_particles", "h", "spacing"),
                    long_name="particles per side (N = n_side^2)",
                    label="n_side (N = n_side^2)", what="Size study: viscosities against N",
                    value=_attribute("n_side")),
    "scheme": Study(kind="scheme_summary", varying=("kernel", "viscous_force", "density"),
                    long_name="SPH scheme, kernel/viscous force/density",
                    label="scheme (kernel/viscous force/density)",
                    what="Scheme study: the viscosities of SPH schemes",
                    value=lambda attrs: scheme_name(attrs["kernel"], attrs["viscous_force"],
                                                    attrs["density"])),
}

#: what the analysed variables of a point and a summary mean
DESCRIPTIONS = {
    "eta_kin": "kinetic viscosity -<P_xy_kin>/shear_rate",
    "eta_pot": "potential (conservative) viscosity -<P_xy_pot>/shear_rate",
    "eta_diss": "dissipative viscosity -<P_xy_diss>/shear_rate",
    "eta_total": "total viscosity -<P_xy>/shear_rate",
    "eta_energy": "energy-balance viscosity <D>/(shear_rate^2 L^2)",
    "rho_mean": "mean SPH density",
    "accel_kurtosis": "kurtosis <a^4>/<a^2>^2 of a_x about its mean (Gaussian 3)",
    "velocity_kurtosis": "kurtosis of the peculiar velocity c_x about its mean (Gaussian 3)",
    "accel_kurtosis_within": "kurtosis of a_x within a sample time, <m4>/<m2^2> over the "
                             "times (accel_kurtosis = within x across)",
    "accel_kurtosis_across": "spread of the a_x variance across sample times, <m2^2>/<m2>^2 "
                             "(1: a steady variance)",
    "sample_cut_time": "time after which the samples of all particles (a_x, c_x, pair counts) "
                       "are kept: the transient cut, or later by MSER on the mean square a_x",
    "rdf": "radial distribution function g(r) after the sample cut",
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
    "transient_cut_index": "index of the first record kept",
    "stationary": "1 if no viscosity drifts beyond its margin (no <name>_stationary is -1)",
    "kinetic_energy_rate": "d<K>/dt of the peculiar kinetic energy over the kept window, "
                           "from its halves (0 in a steady state) [mass length2 time-3]",
    "accel_largest": "mean over sample times of the largest |a_x| among the particles "
                     "[length time-2]",
    "accel_rho_correlation": "Spearman correlation of |a| with rho over the particles of a "
                             "snapshot, mean over the snapshots after the sample cut",
    "accel_vorticity_correlation": "Spearman correlation of |a| with |vorticity| over the "
                                   "particles of a snapshot, mean over the snapshots",
    "drift_max_z": "largest |second-half minus first-half mean| over its standard error, "
                   "over eta_kin, eta_pot, eta_diss, eta_total",
    "drift_max_rel": "largest |second-half minus first-half mean| over |eta_total|",
    "energy_balance_ok": "equivalence of eta_energy and eta_total within eta_total's margin "
                         "(1 holds, 0 undecided, -1 broken)",
    "dissipation_burst_ratio": "largest record of the dissipation rate over its median, after "
                               "the cut (bursts: above 10)",
    "run_failed": "1 if the run blew up (its values come from the records before the failure)",
    "failed": "1 if a run at the reference dt blew up: its values are not to be used",
    "failure": "diagnosis of the blow-up (empty: none)",
    "replica_count": "runs at the reference dt (seeds: independent relaxations) at the point "
                     "that enter the replica spread (none that blew up, broke its energy "
                     "balance or drifts)",
    "steps_run": "time steps the run made (at most its steps: a run that a test stops early)",
    "stop_reason": "why the run stopped: steps (its length), or the test that stopped it",
    "replica_runs": "runs at the reference dt (seeds) at the point, trusted or not",
}

for _name in DRIFTING:
    DESCRIPTIONS[f"{_name}_drift"] = (f"{_name} of the second half of the kept window less "
                                      "that of the first")
    DESCRIPTIONS[f"{_name}_stationary"] = (f"{_name} stationary: its drift within its margin "
                                           "(1 stationary, 0 undecided, -1 drifts)")
for _name in BLOCKED:
    DESCRIPTIONS[f"{_name}_plateau"] = (f"1 if blocking found a plateau for {_name} (else its "
                                        "error is a lower bound: the run is too short)")

KURTOSIS_BLOCKS = 10  # jackknife blocks of the kurtosis error


def describe(ds: xr.Dataset) -> None:
    for name in ("energy_balance_ok", "timestep_verdict",
                 *(f"{q}_stationary" for q in DRIFTING)):
        if name in ds:
            ds[name].attrs.update(VERDICT_FLAGS)
    for name, text in DESCRIPTIONS.items():
        for var, suffix in ((name, ""), (f"{name}_stderr", " (standard error)")):
            if var in ds:
                ds[var].attrs["long_name"] = text + suffix
                if name.startswith("eta"):
                    ds[var].attrs["units"] = "mass length-1 time-1"
    if "eta_kin_stderr" in ds:
        for name in VISCOSITIES + ("rho_mean",):
            ds[f"{name}_stderr"].attrs["method"] = "Flyvbjerg-Petersen blocking after the transient cut"
    for name in VISCOSITIES:
        for suffix, text in (("_replica_sd", "standard deviation across replicas of "),
                             ("_run_stderr", "rms of the replicas' blocking errors of ")):
            if name + suffix in ds:
                ds[name + suffix].attrs.update(long_name=text + name,
                                               units="mass length-1 time-1")
    for name in ("accel_kurtosis_stderr", "velocity_kurtosis_stderr"):
        if name in ds:
            ds[name].attrs["method"] = f"jackknife over up to {KURTOSIS_BLOCKS} blocks of sample times"
