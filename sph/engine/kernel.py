"""The 2D Lucy kernel, Eq. (2) of Ellero, Espanol & Adams (2010).

w(r) = w0 (1 + 3q)(1 - q)^3 for q = r/h < 1, else 0, with w0 = 5/(pi h^2).
h is the *support* of the kernel (not the usual smoothing length): with
kappa = h/dx = 3 a particle on a square lattice has about 28 neighbours.

The forces need only w'(r)/r = -12 w0 (1 - q)^2 / h^2, which has no 1/r. Both
functions take q = min(r/h, 1): they vanish at q = 1, so a loop that clips q
needs no branch for the support. The engine's loops inline them.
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
def lucy_w(q, w0):
    """w [1/length^2] at q = min(r/h, 1); zero at q = 1."""
    omq = 1.0 - q
    return w0 * (1.0 + 3.0 * q) * omq * omq * omq


@njit(cache=True, inline="always")
def lucy_dw_over_r(q, w0, h):
    """w'(r)/r [1/length^4] at q = min(r/h, 1); zero at q = 1."""
    omq = 1.0 - q
    return -12.0 * w0 / (h * h) * omq * omq
