"""The 2D Lucy kernel, Eq. (2) of Ellero, Espanol & Adams (2010).

w(r) = w0 (1 + 3q)(1 - q)^3 for q = r/h < 1, else 0, with w0 = 5/(pi h^2).
h is the *support* of the kernel (not the usual smoothing length): with
kappa = h/dx = 3 a particle on a square lattice has about 28 neighbours.

The derivative used by the forces is w'(r) = -12 w0 (r/h^2)(1 - q)^2, and the
pair forces need only w'(r)/r = -12 w0 (1 - q)^2 / h^2, which has no 1/r.
"""

import math

from numba import njit

#: LLVM fast-math flags of the hot loops: reciprocal, contraction (FMA), no signed
#: zeros, approximate functions. Not reassociation: with it LLVM vectorises sums in
#: an order that depends on memory alignment, and a run is no longer reproducible
#: bit for bit across processes (a checkpoint resumed elsewhere would diverge).
FASTMATH = {"arcp", "contract", "nsz", "afn"}


def lucy_w0(h: float) -> float:
    """Normalisation 5/(pi h^2) [1/length^2] of the 2D Lucy kernel of support h."""
    return 5.0 / (math.pi * h * h)


@njit(cache=True, inline="always")
def lucy_w(r, h, w0):
    """w(r) [1/length^2]; zero at and beyond the support h."""
    q = r / h
    if q >= 1.0:
        return 0.0
    omq = 1.0 - q
    return w0 * (1.0 + 3.0 * q) * omq * omq * omq


@njit(cache=True, inline="always")
def lucy_dw(r, h, w0):
    """w'(r) = dw/dr [1/length^3]; zero at and beyond the support h."""
    q = r / h
    if q >= 1.0:
        return 0.0
    omq = 1.0 - q
    return -12.0 * w0 * r * omq * omq / (h * h)
