"""The third axis: what 3D adds to the 2D loops, compiled to nothing in 2D.

Every z quantity is an array of its own (positions, velocities, displacements and
forces of the particles; dz and v_ij^z, then F_ij^z, of the pairs), and None in 2D.
numba types None as a type of its own, so each function here resolves at compile
time to its 3D code or, for None, to no code at all: the loops are written once for
both dimensions, and in 2D they compile to the same instructions as the 2D loops
without these calls (the golden file of tests/golden is reproduced bit for bit).
A z value read from None is None, and the arithmetic on it here passes the 2D
terms through unchanged. Each function is a stub for Python (it raises) and an
overload for compiled code.
"""

import numpy as np
from numba import types
from numba.extending import overload


def _absent(*values) -> bool:
    """True if any of the numba types ``values`` is None's (at typing time)."""
    return any(isinstance(value, types.NoneType) for value in values)


def dimension_of(z) -> int:
    """The dimension that the numba type of a z array (or None) stands for: 2 or 3; at
    typing time, in overloads."""
    return 2 if _absent(z) else 3


def _compiled_only(name: str):
    raise NotImplementedError(f"zaxis.{name} is resolved at compile time in numba code")


# reading and writing


def at(values, i):
    """values[i], or None for None."""
    _compiled_only("at")


@overload(at, inline="always")
def _at(values, i):
    if _absent(values):
        return lambda values, i: None
    return lambda values, i: values[i]


def put(values, i, value):
    """values[i] = value, nothing when either is None."""
    _compiled_only("put")


@overload(put, inline="always")
def _put(values, i, value):
    if _absent(values, value):
        return lambda values, i, value: None

    def store(values, i, value):
        values[i] = value
    return store


def add_to(values, i, value):
    """values[i] += value (i an index or a tuple of them), nothing when either is None."""
    _compiled_only("add_to")


@overload(add_to, inline="always")
def _add_to(values, i, value):
    if _absent(values, value):
        return lambda values, i, value: None

    def add(values, i, value):
        values[i] += value
    return add


def subtract_from(values, i, value):
    """values[i] -= value, nothing when either is None."""
    _compiled_only("subtract_from")


@overload(subtract_from, inline="always")
def _subtract_from(values, i, value):
    if _absent(values, value):
        return lambda values, i, value: None

    def subtract(values, i, value):
        values[i] -= value
    return subtract


# arithmetic: None in, None out (or the 2D term untouched)


def difference(value, values, j):
    """value - values[j], or None when ``value`` is None."""
    _compiled_only("difference")


@overload(difference, inline="always")
def _difference(value, values, j):
    if _absent(value):
        return lambda value, values, j: None
    return lambda value, values, j: value - values[j]


def product(a, b):
    """a b, or None when either is None."""
    _compiled_only("product")


@overload(product, inline="always")
def _product(a, b):
    if _absent(a, b):
        return lambda a, b: None
    return lambda a, b: a * b


def plus(a, b):
    """a + b, or None when ``a`` is None."""
    _compiled_only("plus")


@overload(plus, inline="always")
def _plus(a, b):
    if _absent(a):
        return lambda a, b: None
    return lambda a, b: a + b


def plus_product(total, a, b):
    """total + a b, or ``total`` itself when ``a`` is None (no addition of zero: the 2D
    expression is left as it is)."""
    _compiled_only("plus_product")


@overload(plus_product, inline="always")
def _plus_product(total, a, b):
    if _absent(a):
        return lambda total, a, b: total
    return lambda total, a, b: total + a * b


def scaled_plus(scale, a, b):
    """scale a + b, or None when ``a`` is None."""
    _compiled_only("scaled_plus")


@overload(scaled_plus, inline="always")
def _scaled_plus(scale, a, b):
    if _absent(a):
        return lambda scale, a, b: None
    return lambda scale, a, b: scale * a + b


def zero_like(values):
    """0.0 to start a sum of ``values``, or None for None."""
    _compiled_only("zero_like")


@overload(zero_like, inline="always")
def _zero_like(values):
    if _absent(values):
        return lambda values: None
    return lambda values: 0.0


def choose(values, in_2d, in_3d):
    """``in_3d``, or ``in_2d`` when ``values`` is None (a count that differs by dimension:
    cell layers, sums)."""
    _compiled_only("choose")


@overload(choose, inline="always")
def _choose(values, in_2d, in_3d):
    if _absent(values):
        return lambda values, in_2d, in_3d: in_2d
    return lambda values, in_2d, in_3d: in_3d


# the periodic z axis


def periodic_image(dz, box_length):
    """The minimum image dz [length] of a difference of two coordinates in [0, L) along
    the plain periodic z axis (Lees-Edwards shifts only across y), or None."""
    _compiled_only("periodic_image")


@overload(periodic_image, inline="always")
def _periodic_image(dz, box_length):
    if _absent(dz):
        return lambda dz, box_length: None

    def image(dz, box_length):
        half = 0.5 * box_length
        return dz - ((box_length if dz > half else 0.0) - (box_length if dz < -half else 0.0))
    return image


def periodic_wrap(values, box_length):
    """Coordinates along the periodic z axis put back into [0, L) in place; nothing for
    None."""
    _compiled_only("periodic_wrap")


@overload(periodic_wrap, inline="always")
def _periodic_wrap(values, box_length):
    if _absent(values):
        return lambda values, box_length: None

    def wrap(values, box_length):
        for i in range(values.shape[0]):
            if values[i] < 0.0 or values[i] >= box_length:
                values[i] -= box_length * np.floor(values[i] / box_length)
                if values[i] >= box_length:  # round-off can leave exactly L
                    values[i] -= box_length
    return wrap


# whole arrays


def zero(values):
    """values[:] = 0, nothing for None."""
    _compiled_only("zero")


@overload(zero, inline="always")
def _zero(values):
    if _absent(values):
        return lambda values: None

    def clear(values):
        values[:] = 0.0
    return clear


def permute(values, order):
    """values[:] = values[order], nothing for None."""
    _compiled_only("permute")


@overload(permute, inline="always")
def _permute(values, order):
    if _absent(values):
        return lambda values, order: None

    def reorder(values, order):
        values[:] = values[order]
    return reorder


def grown(values, needed):
    """A larger copy of ``values`` with room for ``needed`` entries (doubling), or None."""
    _compiled_only("grown")


@overload(grown, inline="always")
def _grown(values, needed):
    if _absent(values):
        return lambda values, needed: None

    def larger(values, needed):
        bigger = np.empty(max(2 * values.shape[0], needed), dtype=values.dtype)
        bigger[: values.shape[0]] = values
        return bigger
    return larger


def with_room(values, needed):
    """``values`` if it holds ``needed`` entries, else a larger copy (:func:`grown`); None
    for None."""
    _compiled_only("with_room")


@overload(with_room, inline="always")
def _with_room(values, needed):
    if _absent(values):
        return lambda values, needed: None

    def room(values, needed):
        if values.shape[0] >= needed:
            return values
        return grown(values, needed)
    return room
