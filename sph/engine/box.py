"""Lees-Edwards geometry of the square (2D) or cubic (3D) periodic box [0, L)^D under shear.

The image of the box above (y + L) is shifted in x by the offset
``shear_rate * L * t mod L`` and moves with +shear_rate * L in x; the image
below is shifted and moves the opposite way (Allen & Tildesley, Sec. 8.2). In 3D
the z axis is plainly periodic (:mod:`sph.engine.zaxis`).
Every pair law is written against :func:`separation`, so a force never knows
whether the box is sheared: with shear_rate = 0 it is an ordinary periodic box.
"""

import math

from numba import njit

from .zaxis import periodic_wrap


@njit(cache=True, inline="always")
def image_offset(shear_rate, box_length, time):
    """x-shift [length] of the image above at ``time``, in [0, L)."""
    return (shear_rate * box_length * time) % box_length


@njit(cache=True, inline="always")
def minimum_image(dx, dy, box_length, offset):
    """The Lees-Edwards minimum image of a difference r_i - r_j = (dx, dy) of two
    positions in the box, and the image used.

    The y image is chosen first (shifting x by the offset), then the minimum image in
    x. Returns (dx, dy, s): s = +1 when the nearest copy of j is its image above, -1 its
    image below, 0 the original. The velocity of that copy is v_j + s * shear_rate * L
    in x, so v_ij^x = v_i^x - v_j^x - s shear_rate L. Written with selects, not branches,
    so that a loop over pairs runs in vector registers; compare and subtract is exact.
    """
    half = 0.5 * box_length
    s = (1.0 if dy > half else 0.0) - (1.0 if dy < -half else 0.0)
    dy -= s * box_length
    dx -= s * offset
    for _ in range(2):  # |dx| < 2L here (offset in [0, L))
        dx -= (box_length if dx > half else 0.0) - (box_length if dx < -half else 0.0)
    return dx, dy, s


@njit(cache=True, inline="always")
def separation(xi, yi, xj, yj, box_length, offset):
    """Minimum-image r_ij = r_i - r_j under Lees-Edwards, and the image used
    (:func:`minimum_image`)."""
    return minimum_image(xi - xj, yi - yj, box_length, offset)


@njit(cache=True)
def wrap(x, y, z, vx, box_length, offset, image_vx):
    """Put particles back into the box; Lees-Edwards shift on crossing y.

    A particle leaving through the top re-enters at the bottom with x shifted
    by -offset and v_x reduced by ``image_vx`` = shear_rate * L (and the
    reverse through the bottom); z (None in 2D) is periodic. Arrays are modified
    in place.
    """
    for i in range(x.shape[0]):
        if y[i] >= box_length:
            y[i] -= box_length
            x[i] -= offset
            vx[i] -= image_vx
        elif y[i] < 0.0:
            y[i] += box_length
            x[i] += offset
            vx[i] += image_vx
        if x[i] < 0.0 or x[i] >= box_length:  # a few a step: no division for the rest
            x[i] -= box_length * math.floor(x[i] / box_length)
            # round-off can leave exactly L after the subtraction
            if x[i] >= box_length:
                x[i] -= box_length
        if y[i] >= box_length:
            y[i] -= box_length
    periodic_wrap(z, box_length)


@njit(cache=True, inline="always")
def streaming_velocity(y, shear_rate, box_length):
    """Imposed shear profile u_x(y) = shear_rate (y - L/2) [length/time], of a number
    or an array.

    Centred on the box so that the streaming momentum is zero; with zero total
    y momentum the choice of origin does not change P_xy.
    """
    return shear_rate * (y - 0.5 * box_length)
