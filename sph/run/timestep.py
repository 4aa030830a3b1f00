"""The time step a run takes: the paper's, else a Courant rule, within the sound and
viscous limits.

Default: the paper's dt (2.3e-4 at Ma 0.1, 2.3e-3 at Ma 3, for its h = 3/32 L).
Elsewhere the same rule that reproduces both: a Courant number of 0.025 on the
larger of c_s and the velocity difference shear_rate L, dt = 0.025 h / max(c_s, shear_rate L).

Limits known before the run, with h the kernel support:
- sound:   dt <= 0.125 h / c_s, the flow limit (:func:`sph.engine.timestep.flow_limit`)
  at the speed of sound;
- viscous: dt <= 0.0175 rho0 h^2 / eta0, the coefficient that stays below the friction
  limit where that limit is lowest, in the clustered states of Ma 3 and large eta0
  (measured: docs/protocol.md). The paper's Ma 3 step exceeds it for eta0 above
  about 0.067, and the Ma 0.1 step for eta0 above about 0.67. That is Lucy's
  limit; another kernel's is divided by its friction rate on the square lattice
  relative to Lucy's (:func:`sph.engine.timestep.lattice_friction`: at kappa = 3, 1.14
  for the cubic spline, 1.52 for the quintic, 1.23 for Wendland C2, 1.05 for the
  quadric), and another viscous force's by its friction rate relative to Eq. (5)'s on
  the same lattice ((a + b) / c over 3 for :class:`sph.engine.forces.ViscousForce`: 10/9
  for the 3D coefficients, 2/3 for Morris's; 5.05 for the artificial viscosity, 16 over
  3 less its regularisation). In 3D the friction rate is that of the cubic lattice,
  against the same 2D Lucy rate at the same kappa (1.47 at kappa = 2 for Lucy and Eq. 5
  with its 3D coefficients, 1.32 at kappa = 3: the continuum's ratio is 35/30).
A dt above the sound or viscous limit is replaced by the limit, and the attributes say
so and why. The force, flow and friction limits are known only at run time: the sheared
runs record the smallest values met (``dt_limit_force_min``, ``dt_limit_flow_min``,
``dt_limit_friction_min``).
"""

import math
from dataclasses import dataclass

from ..engine.timestep import flow_limit, lattice_friction
from .params import Params

#: the paper's dt at each Mach number, for its h / L
PAPER_DT = {0.1: 2.3e-4, 3.0: 2.3e-3}
PAPER_H = 3.0 / 32.0
COURANT = 0.025
VISCOUS_LIMIT = 0.0175


@dataclass(frozen=True)
class TimeStep:
    """The chosen dt [time], how it was chosen, and the limits it was held to [time]."""

    dt: float
    source: str
    limit_sound: float
    limit_viscous: float

    def as_attrs(self) -> dict:
        return {"dt": self.dt, "dt_source": self.source,
                "dt_limit_sound": self.limit_sound, "dt_limit_viscous": self.limit_viscous}


def choose_time_step(params: Params, eta0: float | None = None, factor: float = 1.0) -> TimeStep:
    """dt for ``params`` at viscosity ``eta0`` (default params.eta0), times ``factor``.

    ``factor`` (e.g. 0.5 for the time-step check) applies after the limits.
    """
    if not (math.isfinite(factor) and 0 < factor <= 1):
        raise ValueError(f"dt factor = {factor!r} is not allowed: 0 < factor <= 1")
    eta0 = params.eta0 if eta0 is None else eta0
    h = params.h
    sound = flow_limit(h, params.c_s)
    # the ratios first: exactly 1 for the paper's model, whose limit stays the measured one
    relative = (lattice_friction(params.kernel, params.viscous_force, params.kappa,
                                 params.dimension)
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
