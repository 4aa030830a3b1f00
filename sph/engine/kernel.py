"""The smoothing kernels, all of compact support h: Lucy (the paper's Eq. 2) and four others.

h is the *support* of the kernel (not the usual smoothing length): with
kappa = h/dx = 3 a particle on a square lattice has about 28 neighbours. Each
kernel is w(r) = w0 f(q) with q = r/h and w0 = norm / h^D [1/length^D] in D = 2 or 3
dimensions, so that the integral of w over the disc (2 pi int_0^h r w dr) or the ball
(4 pi int_0^h r^2 w dr) is 1. The norms (2D; 3D), exact integrals of the polynomials:

- ``lucy`` (Lucy 1977; the paper): f = (1 + 3q)(1 - q)^3, norm 5/pi; 105/(16 pi);
- ``cubic`` (the M4 spline of Monaghan & Lattanzio 1985, smoothing length h/2):
  f = 2 (1 - q)^3 - (1 - 2q)_+^3, norm 40/(7 pi); 8/pi;
- ``quintic`` (the M6 spline of Morris et al. 1997, smoothing length h/3):
  f = 243 (1 - q)^5 - 6 (2 - 3q)_+^5 + 15 (1 - 3q)_+^5, norm 63/(478 pi); 9/(40 pi);
- ``wendland-c2`` (Wendland 1995; Dehnen & Aly 2012): f = (1 - q)^4 (1 + 4q), norm 7/pi;
  21/(2 pi);
- ``quadric`` (the density kernel of LAMMPS's sph/rhosum): f = (1 - q^2)^4, norm 5/pi;
  3465/(512 pi).

The kernel functions take w0, so they are the same in both dimensions.
The forces need only w'(r)/r = w0 f'(q) / (q h^2), written here without the
1/q where it cancels (q -> 0) so that no pair divides by zero. Every function
takes q = min(r/h, 1): all vanish at q = 1, so a loop that clips q needs no
branch for the support.

The loops choose the kernel at compile time: they take its name as a literal
string (``numba.literally``) and call :func:`kernel_w` and :func:`kernel_dw_over_r`,
which resolve to the chosen kernel's functions and are inlined, so each kernel
compiles to its own loop with no test per pair (the default's code is the same
as with the Lucy functions written in).
"""

import math
from typing import NamedTuple

from numba import njit, types
from numba.core.errors import TypingError
from numba.extending import overload

#: LLVM fast-math flags of the hot loops: reciprocal, contraction (FMA), no signed
#: zeros, approximate functions. Not reassociation: it reorders sums, and so would
#: change every result against the golden file (tests/golden).
FASTMATH = {"arcp", "contract", "nsz", "afn"}


@njit(cache=True, inline="always")
def lucy_w(q, w0):
    """Lucy w [1/length^D] at q = min(r/h, 1)."""
    omq = 1.0 - q
    return w0 * (1.0 + 3.0 * q) * omq * omq * omq


@njit(cache=True, inline="always")
def lucy_dw_over_r(q, w0, h):
    """Lucy w'(r)/r [1/length^(D+2)] at q = min(r/h, 1): -12 w0 (1 - q)^2 / h^2."""
    omq = 1.0 - q
    return -12.0 * w0 / (h * h) * omq * omq


@njit(cache=True, inline="always")
def cubic_w(q, w0):
    """M4 cubic spline w [1/length^D] at q = min(r/h, 1)."""
    omq = 1.0 - q
    inner = max(1.0 - 2.0 * q, 0.0)
    return w0 * (2.0 * omq * omq * omq - inner * inner * inner)


@njit(cache=True, inline="always")
def cubic_dw_over_r(q, w0, h):
    """M4 w'(r)/r [1/length^(D+2)]: 6 w0 [(1 - 2q)_+^2 - (1 - q)^2] / (q h^2), which is
    6 w0 (3q - 2) / h^2 for q < 1/2."""
    omq = 1.0 - q
    g = 3.0 * q - 2.0 if q < 0.5 else -omq * omq / q
    return 6.0 * w0 / (h * h) * g


@njit(cache=True, inline="always")
def quintic_w(q, w0):
    """M6 quintic spline w [1/length^D] at q = min(r/h, 1)."""
    a = 1.0 - q
    b = max(2.0 - 3.0 * q, 0.0)
    c = max(1.0 - 3.0 * q, 0.0)
    a2, b2, c2 = a * a, b * b, c * c
    return w0 * (243.0 * a2 * a2 * a - 6.0 * b2 * b2 * b + 15.0 * c2 * c2 * c)


@njit(cache=True, inline="always")
def quintic_dw_over_r(q, w0, h):
    """M6 w'(r)/r [1/length^(D+2)]: w0 [-1215 (1 - q)^4 + 90 (2 - 3q)_+^4 - 225 (1 - 3q)_+^4]
    / (q h^2), which is w0 (-1080 + 9720 q^2 - 12150 q^3) / h^2 for q < 1/3."""
    if q < 1.0 / 3.0:
        g = -1080.0 + q * q * (9720.0 - 12150.0 * q)
    else:
        a = 1.0 - q
        b = max(2.0 - 3.0 * q, 0.0)
        a2, b2 = a * a, b * b
        g = (-1215.0 * a2 * a2 + 90.0 * b2 * b2) / q
    return w0 / (h * h) * g


@njit(cache=True, inline="always")
def wendland_c2_w(q, w0):
    """Wendland C2 w [1/length^D] at q = min(r/h, 1)."""
    omq = 1.0 - q
    omq2 = omq * omq
    return w0 * (1.0 + 4.0 * q) * omq2 * omq2


@njit(cache=True, inline="always")
def wendland_c2_dw_over_r(q, w0, h):
    """Wendland C2 w'(r)/r [1/length^(D+2)]: -20 w0 (1 - q)^3 / h^2."""
    omq = 1.0 - q
    return -20.0 * w0 / (h * h) * omq * omq * omq


@njit(cache=True, inline="always")
def quadric_w(q, w0):
    """Quadric w [1/length^D] at q = min(r/h, 1)."""
    omq2 = 1.0 - q * q
    omq4 = omq2 * omq2
    return w0 * omq4 * omq4


@njit(cache=True, inline="always")
def quadric_dw_over_r(q, w0, h):
    """Quadric w'(r)/r [1/length^(D+2)]: -8 w0 (1 - q^2)^3 / h^2."""
    omq2 = 1.0 - q * q
    return -8.0 * w0 / (h * h) * omq2 * omq2 * omq2


#: the dimensions a kernel is normalised in
DIMENSIONS = (2, 3)


class Kernel(NamedTuple):
    """One kernel: its compiled w and w'/r, and its normalisations w0 h^D = a / (b pi)
    as (a, b) in 2D and in 3D."""

    w: object
    dw_over_r: object
    norm_2d: tuple
    norm_3d: tuple


#: the kernels by the name a config or a file gives; the first is the default
KERNELS = {
    "lucy": Kernel(lucy_w, lucy_dw_over_r, (5.0, 1.0), (105.0, 16.0)),
    "cubic": Kernel(cubic_w, cubic_dw_over_r, (40.0, 7.0), (8.0, 1.0)),
    "quintic": Kernel(quintic_w, quintic_dw_over_r, (63.0, 478.0), (9.0, 40.0)),
    "wendland-c2": Kernel(wendland_c2_w, wendland_c2_dw_over_r, (7.0, 1.0), (21.0, 2.0)),
    "quadric": Kernel(quadric_w, quadric_dw_over_r, (5.0, 1.0), (3465.0, 512.0)),
}


def kernel_w0(kernel: str, h: float, dimension: int = 2) -> float:
    """Normalisation w0 = a / (b pi h^D) [1/length^D] of ``kernel`` of support h in
    ``dimension`` D = 2 or 3."""
    chosen = KERNELS[kernel]
    if dimension == 2:
        a, b = chosen.norm_2d
        return a / (b * math.pi * h * h)
    if dimension == 3:
        a, b = chosen.norm_3d
        return a / (b * math.pi * h * h * h)
    raise ValueError(f"dimension {dimension!r}: one of {DIMENSIONS}")


def literal_choice(name, table: dict, what: str):
    """The entry of ``table`` that a compiled loop names by the literal string type ``name``
    (at typing time: the loop then compiles for that entry alone)."""
    if not isinstance(name, types.StringLiteral):
        raise TypingError(f"the {what} must be a literal string (numba.literally), not {name}")
    if name.literal_value not in table:
        raise TypingError(f"no {what} {name.literal_value!r}: one of {', '.join(table)}")
    return table[name.literal_value]


def kernel_w(kernel, q, w0):
    """w [1/length^2] of the kernel named ``kernel`` at q = min(r/h, 1); compiled code only."""
    raise NotImplementedError("kernel_w is resolved at compile time inside numba functions")


def kernel_dw_over_r(kernel, q, w0, h):
    """w'(r)/r [1/length^(D+2)] of the kernel named ``kernel``; compiled code only."""
    raise NotImplementedError("kernel_dw_over_r is resolved at compile time inside numba functions")


@overload(kernel_w, inline="always")
def _kernel_w(kernel, q, w0):
    w = literal_choice(kernel, KERNELS, "kernel").w
    return lambda kernel, q, w0: w(q, w0)


@overload(kernel_dw_over_r, inline="always")
def _kernel_dw_over_r(kernel, q, w0, h):
    dw_over_r = literal_choice(kernel, KERNELS, "kernel").dw_over_r
    return lambda kernel, q, w0, h: dw_over_r(q, w0, h)
