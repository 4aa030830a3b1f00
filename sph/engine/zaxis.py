"""The third axis: what 3D adds to the 2D loops, compiled to nothing in 2D.

Every z quantity is an array of its own (positions, velocities, displacements and
forces of the particles; dz and v_ij^z of the pairs), and None in 2D.
numba types None as a type of its own, so each function here resolves at compile
time to its 3D code or, for None, to no code at all: the loops are written once for
both dimensions, and in 2D they compile to the same instructions as the 2D loops
without these calls (the golden file of tests/golden is reproduced bit for bit).
A z value read from None is None, and the arithmetic on it here passes the 2D
terms through unchanged.

Each function is written as its numba overload: called with the numba types of the
arguments, it returns the code for them. :func:`_compiled` turns it into the function
that compiled code calls (Python code cannot).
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


def _compiled(typing):
    """The function that compiled code calls and numba resolves, inlined, by ``typing``
    (an overload: numba types in, code out); its name and docstring are ``typing``'s."""
    def stub(*args):
        raise NotImplementedError(f"zaxis.{typing.__name__} is resolved at compile time in "
                                  "numba code")
    stub.__name__, stub.__qualname__, stub.__doc__ = (typing.__name__, typing.__qualname__,
                                                      typing.__doc__)
    overload(stub, inline="always")(typing)
    return stub


# reading and writing

@_compiled
def at(values, i):
    """values[i], or None for None."""
    if _absent(values):
        return lambda values, i: None
    return lambda values, i: values[i]


@_compiled
def put(values, i, value):
    """values[i] = value, nothing when either is None."""
    if _absent(values, value):
        return lambda values, i, value: None

    def store(values, i, value):
        values[i] = value
    return store


@_compiled
def add_to(values, i, value):
    """values[i] += value (i an index or a tuple of them), nothing when either is None."""
    if _absent(values, value):
        return lambda values, i, value: None

    def add(values, i, value):
        values[i] += value
    return add


# arithmetic: None in, None out (or the 2D term untouched)

@_compiled
def difference(value, values, j):
    """value - values[j], or None when ``value`` is None."""
    if _absent(value):
        return lambda value, values, j: None
    return lambda value, values, j: value - values[j]


@_compiled
def product(a, b):
    """a b, or None when either is None."""
    if _absent(a, b):
        return lambda a, b: None
    return lambda a, b: a * b


@_compiled
def plus(a, b):
    """a + b, or None when ``a`` is None."""
    if _absent(a):
        return lambda a, b: None
    return lambda a, b: a + b


@_compiled
def plus_product(total, a, b):
    """total + a b, or ``total`` itself when ``a`` is None (no addition of zero: the 2D
    expression is left as it is)."""
    if _absent(a):
        return lambda total, a, b: total
    return lambda total, a, b: total + a * b


@_compiled
def scaled_plus(scale, a, b):
    """scale a + b, or None when ``a`` is None."""
    if _absent(a):
        return lambda scale, a, b: None
    return lambda scale, a, b: scale * a + b


@_compiled
def zero_like(values):
    """0.0 to start a sum of ``values``, or None for None."""
    if _absent(values):
        return lambda values: None
    return lambda values: 0.0


@_compiled
def choose(values, in_2d, in_3d):
    """``in_3d``, or ``in_2d`` when ``values`` is None (a count that differs by dimension:
    cell layers, sums)."""
    if _absent(values):
        return lambda values, in_2d, in_3d: in_2d
    return lambda values, in_2d, in_3d: in_3d


# the periodic z axis

@_compiled
def periodic_image(dz, box_length):
    """The minimum image dz [length] of a difference of two coordinates in [0, L) along
    the plain periodic z axis (Lees-Edwards shifts only across y), or None."""
    if _absent(dz):
        return lambda dz, box_length: None

    def image(dz, box_length):
        half = 0.5 * box_length
        return dz - ((box_length if dz > half else 0.0) - (box_length if dz < -half else 0.0))
    return image


@_compiled
def periodic_wrap(values, box_length):
    """Coordinates along the periodic z axis put back into [0, L) in place; nothing for
    None."""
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

@_compiled
def zero(values):
    """values[:] = 0, nothing for None."""
    if _absent(values):
        return lambda values: None

    def clear(values):
        values[:] = 0.0
    return clear


@_compiled
def permute(values, order):
    """values[:] = values[order], nothing for None."""
    if _absent(values):
        return lambda values, order: None

    def reorder(values, order):
        values[:] = values[order]
    return reorder


@_compiled
def grown(values, needed):
    """A larger copy of ``values`` with room for ``needed`` entries (doubling), or None."""
    if _absent(values):
        return lambda values, needed: None

    def larger(values, needed):
        bigger = np.empty(max(2 * values.shape[0], needed), dtype=values.dtype)
        bigger[: values.shape[0]] = values
        return bigger
    return larger


@_compiled
def with_room(values, needed):
    """``values`` if it holds ``needed`` entries, else a larger copy (:func:`grown`); None
    for None."""
    if _absent(values):
        return lambda values, needed: None

    def room(values, needed):
        if values.shape[0] >= needed:
            return values
        return grown(values, needed)
    return room
