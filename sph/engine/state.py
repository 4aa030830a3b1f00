"""The named state: the setup an integrator is built from, and what the compiled loops
take (the model, the particles, the pair lists).

Plain named tuples of numbers, names and arrays; numba compiles the loops' to structs:
they read ``model.eta0`` or ``particles.vx`` instead of long positional lists.

- :class:`Setup`: what an :class:`~sph.engine.integrate.Integrator` is built from: the
  constants of :class:`Model` but ``w0`` (the kernel gives it), the schemes by name
  (``kernel``, ``viscous_force``, ``density``: :data:`sph.engine.kernel.KERNELS`,
  :data:`sph.engine.forces.VISCOUS_FORCES`, :data:`sph.engine.forces.DENSITIES`) and the
  Verlet ``skin`` [fraction of h] that the list starts from, and the ``dimension``,
  2 (the paper's) or 3.
- :class:`Model`: the constants of the physics [units of L, rho0, 1/shear rate];
  ``shear_rate`` is the imposed one, 0 in a plain periodic box.
- :class:`Particles`: per-particle arrays in storage order (sorted by cell at every
  list rebuild; ``ids`` maps back to the particle labels). ``disp_x``, ``disp_y``
  are the peculiar displacements since the last build; ``pressure_term`` (p/rho^2)
  and ``inv_rho`` are scratch of the force pass. The z arrays (``z``, ``vz``,
  ``disp_z``, ``fz``) are None in 2D (:mod:`sph.engine.zaxis`).
- :class:`PairLists`: the compact list, the pairs the force passes take, with their
  geometry (dx, dy, r, image sign), in compressed rows
  (:func:`sph.engine.neighbours.build_pairs`): the half Verlet list (pairs closer than
  rc at the build, their geometry computed at each step), or the pairs inside h built
  with their geometry where a Verlet list would not outlast a step; ``pair_work`` is
  the passes' scratch, :func:`pair_work_rows` rows a pair. In 3D ``compact_dz`` holds the
  pairs' dz and ``pair_z`` their v_ij^z; both are None in 2D.
"""

from collections import namedtuple

import numpy as np

Setup = namedtuple("Setup", "box_length shear_rate h mass p0 rho0 gamma eta0 "
                             "kernel viscous_force density skin dimension", defaults=(2,))
Model = namedtuple("Model", "box_length shear_rate h w0 mass p0 rho0 gamma eta0")
Particles = namedtuple("Particles", "x y vx vy disp_x disp_y ids d fx fy pressure_term inv_rho "
                                     "z vz disp_z fz")
PairLists = namedtuple("PairLists", "compact_first compact_j compact_geo pair_work "
                                    "compact_dz pair_z")
#: rows of ``PairLists.pair_work``: v_ij (x, y), then the pair's density term or its
#: pressure term, 1/rho_i, 1/rho_j; the force pass writes F_ij over v_ij
#: (:mod:`sph.engine.forces`), and F_ij^z into a sixth row in 3D
PAIR_WORK = 5


def pair_work_rows(dimension: int) -> int:
    """Rows of ``PairLists.pair_work`` in ``dimension`` 2 or 3 (:data:`PAIR_WORK`)."""
    return PAIR_WORK + (dimension == 3)


def new_particles(n: int, dimension: int = 2) -> Particles:
    """Zeroed particle arrays for n particles in ``dimension`` 2 or 3, labels in order."""
    def zeros():
        return np.zeros(n)

    def z_zeros():
        return zeros() if dimension == 3 else None
    return Particles(zeros(), zeros(), zeros(), zeros(), zeros(), zeros(),
                     np.arange(n, dtype=np.int64), zeros(), zeros(), zeros(), zeros(), zeros(),
                     z_zeros(), z_zeros(), z_zeros(), z_zeros())


def new_pair_lists(n: int, capacity: int, dimension: int = 2) -> PairLists:
    """Empty pair lists for n particles with room for ``capacity`` pairs."""
    def z_zeros():
        return np.zeros(capacity) if dimension == 3 else None
    return PairLists(np.zeros(n + 1, dtype=np.uint32), np.zeros(capacity, dtype=np.uint32),
                     np.zeros((4, capacity)), np.zeros((pair_work_rows(dimension), capacity)),
                     z_zeros(), z_zeros())
