"""The numerics: pure functions and compiled loops over plain arrays and named tuples.

kernel (Lucy w, Eq. 2), box (Lees-Edwards geometry), neighbours (cell and Verlet
lists that see the sheared images), forces (density, EOS and the pair forces,
Eqs. 1 and 4-6), stress (the pressure tensor split of Eq. 7), integrate (the
stepper), timestep (the limits of dt that the physics sets). Nothing here imports the
rest of ``sph``; importing the engine points numba's cache at a directory keyed
on the engine's own sources (:mod:`sph.engine.cache`).
"""

from .cache import use_fingerprinted_cache

use_fingerprinted_cache()
