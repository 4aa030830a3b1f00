"""The data contract between the stages: every kind of file, its variables and attributes.

Each file names its kind in the ``sph_kind`` attribute. Readers check it
(:func:`sph.data.netcdf.read_dataset`) against :data:`REQUIRED`; writers take
the names, units and long names from here, and those of a point file and of the
campaign summary from their registry (:mod:`sph.data.variables`), so that a variable
is added in one place. Units are in the project's scales: the box length L, the density rho0 and
the inverse shear rate (mass = rho0 L^D in D = 2 or 3 dimensions).

Kinds: state (``sph relax``), series (``sph shear``), checkpoint, point (``sph
analyse``), timestep_check, summary (``sph summarize``), resolution_summary,
size_summary and scheme_summary (``sph study-summary``, :data:`STUDIES`), wave (``sph
wave``), wave_summary.
"""

from collections import namedtuple

import numpy as np

# the quantity groups of the point file, read with the rest of the contract
from .variables import BLOCKED, DRIFTING, VISCOSITIES, required  # noqa: F401


def format_value(value: float) -> str:
    """Canonical text of a grid value in paths and wildcards: 1e-05, 0.0003, 0.1, 3."""
    return f"{float(value):g}"


#: parts of the shear stress, Eq. (7): P_xy_<part> in a series, eta_<part> in a point
COMPONENTS = ("kin", "pot", "diss")
#: model and run attributes a point and a summary carry over from their series
MODEL_ATTRS = ("n_side", "n_particles", "kappa", "kernel", "viscous_force", "density", "gamma",
               "h", "c_s", "rho0", "box_length", "shear_rate", "steps", "sample_every", "stress_every",
               "accel_every", "dimension")
#: attributes of a state that fix the model a run from it must have
STATE_MODEL = ("n_side", "kappa", "kernel", "viscous_force", "density", "mach", "gamma",
               "rho0", "box_length", "dimension")
#: the value of a model attribute that files written before it existed lack: the
#: dimension came with 3D, and every earlier file is 2D; earlier runs summed the stress at
#: every step
MODEL_DEFAULTS = {"dimension": 2, "stress_every": 1}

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
#: what a state (and a final state) holds besides, in 3D
STATE_3D = ("z", "vz")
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
    "point": required(),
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
