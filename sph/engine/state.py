"""The named state: the setup an integrator is built from, and what the compiled loops
take (the model, the particles, the pair lists).

Plain named tuples of numbers, names and arrays; numba compiles the loops' to structs:
they read ``model.eta0`` or ``particles.vx`` instead of long positional lists.

- :class:`Setup`: what an :class:`~sph.engine.integrate.Integrator` is built from: the
  constants of :class:`Model` but ``w0`` (the kernel gives it), the schemes by name
  (``kernel``, ``viscous_force``, ``density``: :data:`sph.engine.kernel.KERNELS`,
  :data:`sph.engine.forces.VISCOUS_FORCES`, :data:`sph.engine.forces.DENSITIES`) and the
  Verlet ``skin`` [fraction of h] that the list starts from.
- :class:`Model`: the constants of the physics [units of L, rho0, 1/shear rate];
  ``shear_rate`` is the imposed one, 0 in a plain periodic box.
- :class:`Particles`: per-particle arrays in storage order (sorted by cell at every
  list rebuild; ``ids`` maps back to the particle labels). ``disp_x``, ``disp_y``
  are the peculiar displacements since the last build; ``pressure_term`` (p/rho^2)
  and ``inv_rho`` are scratch of the force pass.
- :class:`PairLists`: the compact list, the pairs the force passes take, with their
  geometry (dx, dy, r, image sign), in compressed rows
  (:func:`sph.engine.neighbours.build_pairs`): the half Verlet list (pairs closer than
  rc at the build, their geometry computed at each step), or the pairs inside h built
  with their geometry where a Verlet list would not outlast a step; ``pair_work`` is
  the passes' scratch, :data:`PAIR_WORK` rows a pair.
"""

from collections import namedtuple

import numpy as np

Setup = namedtuple("Setup", "box_length shear_rate h mass p0 rho0 gamma eta0 "
                             "kernel viscous_force density skin")
Model = namedtuple("Model", "box_length shear_rate h w0 mass p0 rho0 gamma eta0")
Particles = namedtuple("Particles", "x y vx vy disp_x disp_y ids d fx fy pressure_term inv_rho")
PairLists = namedtuple("PairLists", "compact_first compact_j compact_geo pair_work")
#: rows of ``PairLists.pair_work``: v_ij (x, y), then the pair's density term or its
#: pressure term, 1/rho_i, 1/rho_j; the force pass writes F_ij over v_ij
#: (:mod:`sph.engine.forces`)
PAIR_WORK = 5


def new_particles(n: int) -> Particles:
    """Zeroed particle arrays for n particles, labels in order."""
    def zeros():
        return np.zeros(n)
    return Particles(zeros(), zeros(), zeros(), zeros(), zeros(), zeros(),
                     np.arange(n, dtype=np.int64), zeros(), zeros(), zeros(), zeros(), zeros())


def new_pair_lists(n: int, capacity: int) -> PairLists:
    """Empty pair lists for n particles with room for ``capacity`` pairs."""
    return PairLists(np.zeros(n + 1, dtype=np.uint32), np.zeros(capacity, dtype=np.uint32),
                     np.zeros((4, capacity)), np.zeros((PAIR_WORK, capacity)))
