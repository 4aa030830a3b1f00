"""The limits on the time step that the physics sets, with h the kernel support:

- flow:     dt <= 0.125 h / |c|max, the peculiar velocity (in the kinetic regime it can
  exceed c_s; at c_s it is the usual sound limit 0.25 h_sml / c_s with h_sml = h / 2);
- force:    dt <= 0.25 sqrt(h / |a|max);
- friction: dt <= 1 / max_i sum_j k_ij, the Gershgorin bound of the friction matrix of
  Eq. (5) on the actual configuration
  (:meth:`sph.engine.integrate.Integrator.friction_rate`);

and a model's friction rate on the square lattice (:func:`lattice_friction`), which
compares kernels and viscous forces at one kappa. The choice of dt that runs take is
run policy (:mod:`sph.run.timestep`).
"""

import math

import numpy as np

from .forces import VISCOUS_FORCES
from .kernel import KERNELS, kernel_w0

#: Courant numbers of the flow and force limits
FLOW_LIMIT = 0.125
FORCE_LIMIT = 0.25


def force_limit(h: float, max_acceleration: float) -> float:
    """dt <= 0.25 sqrt(h / |a|max); infinite when nothing accelerates, 0 if not finite."""
    if not math.isfinite(max_acceleration):
        return 0.0
    return FORCE_LIMIT * math.sqrt(h / max_acceleration) if max_acceleration > 0 else math.inf


def flow_limit(h: float, max_speed: float) -> float:
    """dt <= 0.125 h / |c|max; infinite at rest, 0 if not finite."""
    if not math.isfinite(max_speed):
        return 0.0
    return FLOW_LIMIT * h / max_speed if max_speed > 0 else math.inf


def friction_limit(rate: float) -> float:
    """dt <= 1 / rate for the largest friction rate [1/time]; infinite without friction."""
    if not math.isfinite(rate):
        return 0.0
    return 1.0 / rate if rate > 0 else math.inf


def lattice_friction(kernel: str, viscous_force: str, kappa: float, dimension: int = 2) -> float:
    """The friction rate of a particle of the square (cubic, in 3D) lattice of spacing 1
    with support kappa, over eta0 / m (:meth:`sph.engine.forces.ViscousForce.lattice_rate`),
    dimensionless, to compare models at one kappa.

    The few dozen kernel values are taken from the kernels' Python functions, which give
    the compiled ones' bits: loading the compiled scalar kernels would cost a run 0.34 s."""
    chosen, w0 = KERNELS[kernel], kernel_w0(kernel, kappa, dimension)
    w, dw_over_r = chosen.w.py_func, chosen.dw_over_r.py_func
    k = np.arange(-math.ceil(kappa), math.ceil(kappa) + 1)
    axes = np.meshgrid(*[k] * dimension)
    q = (np.hypot(*axes) if dimension == 2 else np.sqrt(sum(c * c for c in axes))).ravel() / kappa
    q = [float(qj) for qj in q[(q > 0) & (q < 1)]]
    d = w(0.0, w0) + sum(w(qj, w0) for qj in q)
    rates = [abs(dw_over_r(qj, w0, kappa)) for qj in q]
    return VISCOUS_FORCES[viscous_force].lattice_rate(rates, q, d, dimension)
