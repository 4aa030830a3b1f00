"""Choice of the time step, checked against the stability limits.

Default: the paper's dt (2.3e-4 at Ma 0.1, 2.3e-3 at Ma 3, for its h = 3/32 L).
Elsewhere the same rule that reproduces both: a Courant number of 0.025 on the
larger of c_s and the velocity difference shear_rate L, dt = 0.025 h / max(c_s, shear_rate L).

Limits, with h the kernel support:
- sound:   dt <= 0.125 h / c_s (the usual 0.25 h_sml / c_s with h_sml = h / 2);
- viscous: dt <= 0.0175 rho0 h^2 / eta0. The friction limit below is about
  0.041 rho0 h^2 / eta0 on a lattice and 0.036 on a relaxed state, but where
  particles cluster and thin out (Ma 3, large eta0, <rho> 1.13) it fell to
  0.0205 over a 1.1e6-step run at Ma 3, eta0 = 1. Measured there (N = 32^2):
  0.035 blew up at step 290,400 after dissipation bursts (max/median of D 1500);
  0.025 and 0.0175 ran the full 1.1e6 steps with D = eta_total shear_rate^2 L^2
  in every tenth and max/median of D 1.13 and 1.15. 0.0175 is the one below the
  Gershgorin bound met there. The paper's Ma 3 step exceeds it for eta0 above
  about 0.067, and the Ma 0.1 step for eta0 above about 0.67. That is Lucy's
  limit; another kernel's is divided by its friction rate on the square lattice
  relative to Lucy's (:func:`lattice_friction`: at kappa = 3, 1.14 for the cubic
  spline, 1.52 for the quintic, 1.23 for Wendland C2, 1.05 for the quadric), and
  another viscous force's by its friction rate relative to Eq. (5)'s on the same
  lattice ((a + b) / c over 3 for :class:`sph.engine.forces.ViscousForce`: 10/9 for
  the 3D coefficients, 2/3 for Morris's; 5.05 for the artificial viscosity, 16 over 3
  less its regularisation);
- force:   dt <= 0.25 sqrt(h / |a|max), and
- flow:    dt <= 0.125 h / |c|max (the peculiar velocity: in the kinetic regime
  it can exceed c_s), and
- friction: dt <= 1 / max_i sum_j k_ij, the Gershgorin bound of the friction
  matrix of Eq. (5) on the actual configuration
  (:meth:`sph.engine.integrate.Integrator.friction_rate`), all three known only at run
  time: the runs record the smallest values met (``dt_limit_force_min``,
  ``dt_limit_flow_min``, ``dt_limit_friction_min``).
A dt above the sound or viscous limit is replaced by the limit, and the
attributes say so and why.
"""

import math
from dataclasses import dataclass

import numpy as np

from .forces import VISCOUS_FORCES
from .kernel import KERNELS, kernel_w0

PAPER_DT = {0.1: 2.3e-4, 3.0: 2.3e-3}
PAPER_H = 3.0 / 32.0
COURANT = 0.025
SOUND_LIMIT = 0.125
VISCOUS_LIMIT = 0.0175
FORCE_LIMIT = 0.25


@dataclass(frozen=True)
class TimeStep:
    """The chosen dt and how it was chosen."""

    dt: float
    source: str
    limit_sound: float
    limit_viscous: float

    def as_attrs(self) -> dict:
        return {"dt": self.dt, "dt_source": self.source,
                "dt_limit_sound": self.limit_sound, "dt_limit_viscous": self.limit_viscous}


def force_limit(h: float, max_acceleration: float) -> float:
    """dt <= 0.25 sqrt(h / |a|max); infinite when nothing accelerates, 0 if not finite."""
    if not math.isfinite(max_acceleration):
        return 0.0
    return FORCE_LIMIT * math.sqrt(h / max_acceleration) if max_acceleration > 0 else math.inf


def flow_limit(h: float, max_speed: float) -> float:
    """dt <= 0.125 h / |c|max; infinite at rest, 0 if not finite."""
    if not math.isfinite(max_speed):
        return 0.0
    return SOUND_LIMIT * h / max_speed if max_speed > 0 else math.inf


def friction_limit(rate: float) -> float:
    """dt <= 1 / rate for the largest friction rate [1/time]; infinite without friction."""
    if not math.isfinite(rate):
        return 0.0
    return 1.0 / rate if rate > 0 else math.inf


def lattice_friction(kernel: str, viscous_force: str, kappa: float) -> float:
    """The friction rate of a particle of the square lattice of spacing 1 with support
    kappa, over eta0 / m (:meth:`sph.engine.forces.ViscousForce.lattice_rate`),
    dimensionless, to compare models at one kappa."""
    chosen, w0 = KERNELS[kernel], kernel_w0(kernel, kappa)
    k = np.arange(-math.ceil(kappa), math.ceil(kappa) + 1)
    x, y = np.meshgrid(k, k)
    q = np.hypot(x, y).ravel() / kappa
    q = [float(qj) for qj in q[(q > 0) & (q < 1)]]
    d = chosen.w(0.0, w0) + sum(chosen.w(qj, w0) for qj in q)
    dw_over_r = [abs(chosen.dw_over_r(qj, w0, kappa)) for qj in q]
    return VISCOUS_FORCES[viscous_force].lattice_rate(dw_over_r, q, d)


def choose_time_step(params, eta0: float | None = None, factor: float = 1.0) -> TimeStep:
    """dt for ``params`` (a :class:`sph.run.params.Params`) at viscosity ``eta0``
    (default params.eta0), times ``factor``.

    ``factor`` (e.g. 0.5 for the time-step check) applies after the limits.
    """
    if not (math.isfinite(factor) and 0 < factor <= 1):
        raise ValueError(f"dt factor = {factor!r} is not allowed: 0 < factor <= 1")
    eta0 = params.eta0 if eta0 is None else eta0
    h = params.h
    sound = SOUND_LIMIT * h / params.c_s
    # the ratios first: exactly 1 for the paper's model, whose limit stays the measured one
    relative = (lattice_friction(params.kernel, params.viscous_force, params.kappa)
                / lattice_friction("lucy", "espanol-revenga", params.kappa))
    viscous = VISCOUS_LIMIT * params.rho0 * h * h / eta0 / relative
    paper = next((dt for ma, dt in PAPER_DT.items() if math.isclose(params.mach, ma)), None)
    if params.dt is not None:
        dt, source = params.dt, "given"
    elif paper is not None and math.isclose(h / params.box_length, PAPER_H):
        dt, source = paper, "paper"
    else:
        dt = COURANT * h / max(params.c_s, params.shear_rate * params.box_length)
        source = "Courant 0.025 on max(c_s, shear_rate L)"
    if dt > min(sound, viscous):
        which, limit = ("sound", sound) if sound < viscous else ("viscous", viscous)
        source = f"{which} limit ({source} dt {dt:.4g} exceeds it)"
        dt = limit
    if factor != 1.0:
        source = f"{source}, times {factor:g}"
    return TimeStep(dt * factor, source, sound, viscous)
