"""SPH density, equation of state and pair forces, Eqs. (1) and (4)-(6).

A force evaluation takes the compact list: pairs in compressed rows with their
geometry (dx, dy, r, image; dz in 3D, :mod:`sph.engine.zaxis`). It is the Verlet list's pairs, whose geometry
:func:`pair_geometry` computes at each step (those beyond the support h add exactly
nothing), or, where a list would last one step, the pairs inside h, which the list
build writes with their geometry (:mod:`sph.engine.neighbours`). Then two passes
over it, which do no geometry:

1. :func:`density_pass`: number density d_i = sum_k w(r_ik), self term
   included (Eq. 1), or its continuity-equation update (:data:`DENSITIES`).
2. :func:`force_pass`: p_i = p0 [(rho_i/rho0)^gamma - 1] (Eq. 6) with
   rho_i = m d_i, then for every pair once

   F_ij^cons = -m^2 (p_i/rho_i^2 + p_j/rho_j^2) w'_ij e_ij              (Eq. 4)
   F_ij^diss = (eta0 m^2 / 3) w'_ij / (rho_i rho_j r_ij)
               [4 (e_ij . v_ij) e_ij + 5 v_ij]                          (Eq. 5)

   (in 3D 5 (e_ij . v_ij) e_ij: :data:`VISCOUS_FORCES`)

   added to i and subtracted from j (momentum is conserved pair by pair).
   v_ij includes the image velocity across the Lees-Edwards edge. Eq. (5) is
   one of the :data:`VISCOUS_FORCES`: those of the form
   (eta0 m^2 / c) w'_ij / (rho_i rho_j r_ij) [b (e_ij . v_ij) e_ij + a v_ij]
   (:class:`ViscousForce`) and Monaghan's artificial viscosity
   (:class:`ArtificialViscosity`).

The pair loop also sums, split by force, the virial W^ab = sum_{i<j} r_ij^a F_ij^b
and the dissipation rate D = -sum_{i<j} v_ij . F_ij^diss >= 0, so the stress
split of Eq. (7) falls out of the force loop instead of being recomputed. It runs
in vector registers: the particles' values are gathered for each pair first, the
sums are kept in lanes of a fixed order (:data:`SUM_LANES`), and the pair forces
are scattered to the particles after.
Layout of ``obs`` (summed into, so a caller can accumulate over steps): see
:data:`sph.engine.stress.OBSERVABLES`. Both passes take the particles, the pair
lists and the model as named tuples (:mod:`sph.engine.state`).
"""

import math
from typing import NamedTuple

import numpy as np
from numba import njit, types
from numba.extending import overload

from .box import minimum_image
from .kernel import FASTMATH, kernel_dw_over_r, kernel_w, literal_choice
from .stress import WC_XX, WC_XY, WC_YY, WC_ZZ, WD_XX, WD_XY, WD_YX, WD_YY, D
from .zaxis import (add_to, at, choose, difference, dimension_of, periodic_image, plus,
                    plus_product, product, put, scaled_plus, zero, zero_like)


class ViscousForce(NamedTuple):
    """F^diss = (eta0 m^2 / c) w' / (rho_i rho_j r) [b (e . v) e + a v]: its a, c, and b
    in 2D and in 3D.

    On the affine shear v_ij = shear_rate y_ij e_x of a uniform fluid, the
    continuum limit of the (A5) stress gives eta_diss / eta0 = (a + b/(D + 2)) / (2c)
    for any kernel normalised in D dimensions: with u = r/|r|, the angular means are
    <u_y^2> = 1/D and <u_x^2 u_y^2> = 1/(D (D + 2)), and int w' r d^Dr = -D. So the
    paper's 2D coefficients (a, b, c) = (5, 4, 3) give eta0, and in 3D b = 5 does: the
    form of Espanol & Revenga (PRE 67, 026705, 2003) in 3D with zero bulk viscosity,
    5/3 [v + (e . v) e]. The pair's friction rate is (a + b) / c times
    eta0 |w'| / (r m d_i d_j) (the largest eigenvalue of a I + b e e).
    """

    a: float
    b_2d: float
    b_3d: float
    c: float

    def b(self, dimension: int) -> float:
        """The coefficient of (e . v) e in ``dimension`` 2 or 3."""
        return self.b_2d if dimension == 2 else self.b_3d

    def continuum(self, dimension: int) -> float:
        """eta_diss / eta0 on the affine shear of a uniform fluid, continuum limit."""
        return (self.a + self.b(dimension) / (dimension + 2)) / (2 * self.c)

    def attrs(self, eta0: float, rho0: float, c_s: float, h: float, dimension: int = 2) -> dict:
        """What a run records of this force beyond its name: nothing."""
        return {}

    def lattice_rate(self, dw_over_r, q, d: float, dimension: int = 2) -> float:
        """The friction rate of a particle of a uniform lattice over eta0 / m, in lattice
        units (spacing 1, so that rho / rho0 = d): (a + b) / c sum_j |w'/r| / d^2, from
        the |w'/r| and q = r/h of its neighbours and its number density d."""
        return (self.a + self.b(dimension)) / self.c * sum(dw_over_r) / (d * d)


class ArtificialViscosity(NamedTuple):
    """Monaghan's artificial viscosity (Monaghan 1992), with alpha set by eta0:

    F^diss = -m^2 Pi_ij w' e,   Pi_ij = -alpha c_s mu_ij / rho_bar,
    mu_ij = h (r_ij . v_ij) / (r^2 + epsilon h^2) for approaching pairs (r . v < 0), else 0,

    with rho_bar = (rho_i + rho_j) / 2, h the support, c_s the reference speed of
    sound and epsilon = 0.01 (as LAMMPS's sph/taitwater, which is this force with the
    Lucy kernel). It is the b term of :class:`ViscousForce` with b eta0 / c = alpha c_s h
    rho0 on half of the directions: on the affine shear (r . v = shear_rate x y) the
    switch keeps the quadrants x y < 0, half of the angular weight e_x^2 e_y^2, so
    eta_diss = b eta0 / (16 c) = alpha rho0 c_s h / 16 (up to the regularisation, which
    lowers it by 4.4% with the Lucy kernel). In D dimensions the angular weight is
    1/(D (D + 2)), so ``scale`` is 4 (D + 2): 16 in 2D, 20 in 3D. In a sheared run it is
    lower: the switch
    makes eta_diss depend at first order on the anisotropy of the pair distribution and
    on the non-affine relative velocities (0.88 eta0 at Ma 0.1, eta0 = 0.1 with Lucy,
    tests/test_dynamics.py). ``scale`` = alpha rho0 c_s h / eta0 = 16
    makes that eta0: a campaign sweeps eta0 as for the other forces, and the file records
    alpha = 16 eta0 / (rho0 c_s h) (0.17 at Ma 0.1, eta0 = 0.01, h = 3/32). A pair's
    friction rate is 2 scale eta0 |w'| r / (rho0 (d_i + d_j) (r^2 + epsilon h^2)) when it
    approaches: about ``scale`` eta0 |w'| / (r m d^2) on a uniform fluid, against Eq.
    (5)'s 3.
    """

    epsilon: float

    @staticmethod
    def scale(dimension: int) -> float:
        """alpha rho0 c_s h / eta0 = 4 (D + 2)."""
        return 4.0 * (dimension + 2)

    def attrs(self, eta0: float, rho0: float, c_s: float, h: float, dimension: int = 2) -> dict:
        """alpha = scale eta0 / (rho0 c_s h), the coefficient as the literature gives it."""
        return {"alpha": self.scale(dimension) * eta0 / (rho0 * c_s * h)}

    def lattice_rate(self, dw_over_r, q, d: float, dimension: int = 2) -> float:
        """As :meth:`ViscousForce.lattice_rate`, every pair approaching: scale sum_j
        |w'/r| q^2 / (q^2 + epsilon) / d (1/rho_bar: one power of the density)."""
        return self.scale(dimension) * sum(w * qj * qj / (qj * qj + self.epsilon)
                                           for w, qj in zip(dw_over_r, q)) / d


#: the dissipative pair forces by the name a config or a file gives; the first is the default
VISCOUS_FORCES = {
    # the paper's Eq. (5): Espanol & Revenga's form with the 2D coefficients -> eta0; in 3D
    # their 3D coefficients -> eta0
    "espanol-revenga": ViscousForce(5.0, 4.0, 5.0, 3.0),
    # the 3D coefficients used in 2D, 5/3 [v + (e . v) e] (LAMMPS sdpd/taitwater/isothermal,
    # zeta = 0) -> 25/24 eta0; in 3D the same as espanol-revenga
    "espanol-revenga-3d": ViscousForce(5.0, 5.0, 5.0, 3.0),
    # Morris, Fox & Zhu (1997), 2 eta0 m^2 w' v / (rho_i rho_j r) -> eta0
    "morris": ViscousForce(2.0, 0.0, 0.0, 1.0),
    # Monaghan (1992), alpha = 16 eta0 / (rho0 c_s h) (20 in 3D) -> eta0 (less 4.4%, Lucy
    # in 2D); LAMMPS sph/taitwater
    "monaghan": ArtificialViscosity(0.01),
}


#: how the number density is obtained, by the name a config or a file gives; the first is
#: the default
DENSITIES = {
    "summation": "d_i = sum_j w(r_ij), self term included (Eq. 1)",
    # the time derivative of the summation: exact for exact time integration, so the two
    # differ by the integration error, O(dt) (the rate sees r at the step's end with the
    # half-step velocity, as the forces do)
    "continuity": "d_i(t + dt) = d_i(t) + dt sum_j (w'_ij / r_ij) (r_ij . v_ij), a state "
                  "integrated from the summation density of the run's first configuration",
}


def density_start(density, d_old, w_self):
    """A particle's density before its pairs are added: the self term w(0) (summation)
    or its density at the last step (continuity); compiled code only."""
    raise NotImplementedError("density_start is resolved at compile time in numba code")


def pair_density(density, kernel, q, w0, h, dt_r_dot_v):
    """What a pair adds to each of its densities [1/length^2]: w(q) (summation) or
    dt (w'/r) (r_ij . v_ij) (continuity), from q = min(r/h, 1) and dt (r_ij . v_ij)
    [length^2]; compiled code only."""
    raise NotImplementedError("pair_density is resolved at compile time in numba code")


def _summed(density) -> bool:
    """True if the literal string type ``density`` names the summation density."""
    literal_choice(density, DENSITIES, "density")
    return density.literal_value == "summation"


@overload(density_start, inline="always")
def _density_start(density, d_old, w_self):
    if _summed(density):
        return lambda density, d_old, w_self: w_self
    return lambda density, d_old, w_self: d_old


@overload(pair_density, inline="always")
def _pair_density(density, kernel, q, w0, h, dt_r_dot_v):
    if _summed(density):
        return lambda density, kernel, q, w0, h, dt_r_dot_v: kernel_w(kernel, q, w0)
    return lambda density, kernel, q, w0, h, dt_r_dot_v: (
        kernel_dw_over_r(kernel, q, w0, h) * dt_r_dot_v)


def viscous_constants(viscous_force, eta0, m2, rho0, h, z):
    """The loop constants of the viscous force named ``viscous_force``: its prefactor
    (eta0 m^2 / c, or 2 scale eta0 m^2 / rho0 for the artificial viscosity) and epsilon
    h^2 [length^2] (0 for the others); ``z`` is any z array of the state (None in 2D),
    whose type gives the dimension; compiled code only."""
    raise NotImplementedError("viscous_constants is resolved at compile time in numba code")


def viscous_pair(viscous_force, constants, wr, inv_rho_i, inv_rho_j, dx, dy, dz, r, dvx, dvy,
                 dvz):
    """F_ij^diss (x, y, z) [mass length/time^2] of the viscous force named ``viscous_force``
    on a pair (``wr`` = w'/r, r_ij = (dx, dy, dz), v_ij = (dvx, dvy, dvz); the z parts None
    in 2D); compiled code only."""
    raise NotImplementedError("viscous_pair is resolved at compile time in numba code")


def friction_scale(viscous_force, eta0, mass, rho0, z):
    """The friction rate's prefactor [length^(D+2)/time] (``z`` as for
    :func:`viscous_constants`); compiled code only."""
    raise NotImplementedError("friction_scale is resolved at compile time in numba code")


def pair_friction(viscous_force, scaled_wr, d_i, d_j, r, h):
    """A pair's friction rate [1/time] from friction_scale |w'/r|; compiled code only."""
    raise NotImplementedError("pair_friction is resolved at compile time in numba code")


def _chosen(viscous_force):
    return literal_choice(viscous_force, VISCOUS_FORCES, "viscous force")


# Each overload returns the chosen force's code with its coefficients as constants of
# the closure, so LLVM folds them into the loop (read from the model at run time, the
# paper's results differed in the last bit).
@overload(viscous_constants, inline="always")
def _viscous_constants(viscous_force, eta0, m2, rho0, h, z):
    chosen = _chosen(viscous_force)
    if isinstance(chosen, ViscousForce):
        c = chosen.c
        return lambda viscous_force, eta0, m2, rho0, h, z: (eta0 * m2 / c, 0.0)
    # 1/rho_bar = 2/(rho_i + rho_j)
    scale, epsilon = 2.0 * chosen.scale(dimension_of(z)), chosen.epsilon
    return lambda viscous_force, eta0, m2, rho0, h, z: (scale * eta0 * m2 / rho0,
                                                        epsilon * h * h)


@overload(viscous_pair, inline="always")
def _viscous_pair(viscous_force, constants, wr, inv_rho_i, inv_rho_j, dx, dy, dz, r, dvx, dvy,
                  dvz):
    chosen = _chosen(viscous_force)
    if isinstance(chosen, ViscousForce):
        a, b = chosen.a, chosen.b(dimension_of(dz))

        def linear(viscous_force, constants, wr, inv_rho_i, inv_rho_j, dx, dy, dz, r, dvx, dvy,
                   dvz):
            fd = constants[0] * wr * inv_rho_i * inv_rho_j
            along = b * plus_product(dx * dvx + dy * dvy, dz, dvz) / (r * r)
            return (fd * (along * dx + a * dvx), fd * (along * dy + a * dvy),
                    product(fd, scaled_plus(along, dz, product(a, dvz))))
        return linear

    def artificial(viscous_force, constants, wr, inv_rho_i, inv_rho_j, dx, dy, dz, r, dvx, dvy,
                   dvz):
        prefactor, epsilon_h2 = constants
        approach = min(plus_product(dx * dvx + dy * dvy, dz, dvz), 0.0)
        fd = (prefactor * wr * approach * inv_rho_i * inv_rho_j
              / ((inv_rho_i + inv_rho_j) * (r * r + epsilon_h2)))
        return fd * dx, fd * dy, product(fd, dz)
    return artificial


@overload(friction_scale, inline="always")
def _friction_scale(viscous_force, eta0, mass, rho0, z):
    chosen = _chosen(viscous_force)
    if isinstance(chosen, ViscousForce):
        friction = (chosen.a + chosen.b(dimension_of(z))) / chosen.c
        return lambda viscous_force, eta0, mass, rho0, z: friction * eta0 / mass
    scale = 2.0 * chosen.scale(dimension_of(z))
    return lambda viscous_force, eta0, mass, rho0, z: scale * eta0 / rho0


@overload(pair_friction, inline="always")
def _pair_friction(viscous_force, scaled_wr, d_i, d_j, r, h):
    chosen = _chosen(viscous_force)
    if isinstance(chosen, ViscousForce):
        return lambda viscous_force, scaled_wr, d_i, d_j, r, h: scaled_wr / (d_i * d_j)
    epsilon = chosen.epsilon
    return lambda viscous_force, scaled_wr, d_i, d_j, r, h: (
        scaled_wr * r * r / ((r * r + epsilon * h * h) * (d_i + d_j)))


#: the largest integral EOS exponent raised by products instead of libm's pow
MAX_PRODUCT_EXPONENT = 64


@njit(cache=True, inline="always")
def eos_pressure(rho, p0, rho0, gamma):
    """p = p0 [(rho/rho0)^gamma - 1] [mass/time^2], Eq. (6).

    An integral gamma (the paper's 7) is raised by repeated squaring, four products
    for 7 (within a few ulp of pow), instead of a call of libm's pow for every
    particle at every step (about 8% of a step at N = 1024).
    """
    ratio = rho / rho0
    exponent = int(min(gamma, MAX_PRODUCT_EXPONENT + 0.5))
    if exponent != gamma:
        return p0 * (ratio ** gamma - 1.0)
    power = 1.0
    while exponent:
        if exponent & 1:
            power *= ratio
        ratio *= ratio
        exponent >>= 1
    return p0 * (power - 1.0)


@njit(cache=True, fastmath=FASTMATH)
def pair_geometry(particles, lists, model, offset):
    """The geometry of every pair of the pair list, a Verlet list here (its rows copied
    at each build): dx, dy, r [length] and the image sign s of
    :func:`sph.engine.box.separation` (dz into ``lists.compact_dz`` in 3D), and v_ij
    [length/time] with the image velocity into rows 0 and 1 of ``lists.pair_work`` (v_ij^z
    into ``lists.pair_z``), as :func:`pair_velocities`.

    The pairs beyond h stay in the list: every kernel vanishes at q = 1, so they add
    exactly nothing, which costs less than taking them out. Two loops: the differences
    of the gathered positions and velocities, then the minimum image
    (:func:`sph.engine.box.minimum_image`) over contiguous columns, in vector registers.
    """
    x, y, vx, vy = particles.x, particles.y, particles.vx, particles.vy
    z, vz = particles.z, particles.vz
    compact_first, compact_j, geometry = lists.compact_first, lists.compact_j, lists.compact_geo
    work = lists.pair_work
    geometry_dz, work_z = lists.compact_dz, lists.pair_z
    box_length = model.box_length
    image_vx = model.shear_rate * box_length
    n = x.shape[0]
    for i in range(np.uint64(n)):
        xi = x[i]
        yi = y[i]
        zi = at(z, i)
        vxi = vx[i]
        vyi = vy[i]
        vzi = at(vz, i)
        for k in range(np.uint64(compact_first[i]), np.uint64(compact_first[i + 1])):
            j = compact_j[k]
            geometry[0, k] = xi - x[j]
            geometry[1, k] = yi - y[j]
            put(geometry_dz, k, difference(zi, z, j))
            work[0, k] = vxi - vx[j]
            work[1, k] = vyi - vy[j]
            put(work_z, k, difference(vzi, vz, j))
    # unsigned indices: numba tests a signed index for a negative value (from the end)
    for k in range(np.uint64(compact_first[n])):
        dx, dy, s = minimum_image(geometry[0, k], geometry[1, k], box_length, offset)
        dz = periodic_image(at(geometry_dz, k), box_length)
        geometry[0, k] = dx
        geometry[1, k] = dy
        put(geometry_dz, k, dz)
        geometry[2, k] = math.sqrt(plus_product(dx * dx + dy * dy, dz, dz))
        geometry[3, k] = s
        work[0, k] -= s * image_vx


@njit(cache=True, fastmath=FASTMATH)
def pair_velocities(particles, lists, model):
    """v_ij [length/time] of each pair of a pair list built with its geometry (in the
    kinetic regime), with the image velocity, into rows 0 and 1 of ``lists.pair_work``
    (:data:`sph.engine.state.PAIR_WORK`), and v_ij^z into ``lists.pair_z`` in 3D, for the
    density and force passes."""
    vx, vy, vz = particles.vx, particles.vy, particles.vz
    compact_first, compact_j, compact_geo = lists.compact_first, lists.compact_j, lists.compact_geo
    work, work_z = lists.pair_work, lists.pair_z
    image_vx = model.shear_rate * model.box_length
    for i in range(np.uint64(vx.shape[0])):
        vxi = vx[i]
        vyi = vy[i]
        vzi = at(vz, i)
        for k in range(np.uint64(compact_first[i]), np.uint64(compact_first[i + 1])):
            j = compact_j[k]
            work[0, k] = vxi - vx[j] - compact_geo[3, k] * image_vx
            work[1, k] = vyi - vy[j]
            put(work_z, k, difference(vzi, vz, j))


@njit(cache=True, fastmath=FASTMATH)
def density_pass(particles, lists, model, dt, kernel, density):
    """Number densities into ``particles.d`` from the compact list and the pair
    velocities (:func:`pair_velocities`).

    ``kernel`` and ``density`` are names (:data:`sph.engine.kernel.KERNELS`,
    :data:`DENSITIES`) as literal strings; the continuity density advances by
    ``dt`` [time] with the velocities as they are (dt = 0 leaves it). Each pair's term
    is computed over contiguous columns (in vector registers) into row 2 of
    ``lists.pair_work``, and then added to its two particles.
    """
    d = particles.d
    compact_first, compact_j, geometry = lists.compact_first, lists.compact_j, lists.compact_geo
    work = lists.pair_work
    h, w0 = model.h, model.w0
    n = d.shape[0]
    inv_h = 1.0 / h
    # unsigned indices: numba tests a signed index for a negative value (from the end)
    geometry_dz, work_z = lists.compact_dz, lists.pair_z
    for k in range(np.uint64(compact_first[n])):
        r_dot_v = plus_product(geometry[0, k] * work[0, k] + geometry[1, k] * work[1, k],
                               at(geometry_dz, k), at(work_z, k))
        work[2, k] = pair_density(density, kernel, min(geometry[2, k] * inv_h, 1.0), w0, h,
                                  dt * r_dot_v)
    w_self = kernel_w(kernel, 0.0, w0)
    for i in range(n):
        d[i] = density_start(density, d[i], w_self)
    for i in range(np.uint64(n)):
        di = 0.0
        for k in range(np.uint64(compact_first[i]), np.uint64(compact_first[i + 1])):
            di += work[2, k]
            d[compact_j[k]] += work[2, k]
        d[i] += di


@njit(cache=True, fastmath=FASTMATH)
def _pair_inputs(particles, lists, model):
    """The pressures (Eq. 6), then what each pair of the compact list needs of its two
    particles besides v_ij, gathered into rows 2-4 of ``lists.pair_work``:
    p_i/rho_i^2 + p_j/rho_j^2 [length^4/(mass time^2)], 1/rho_i and 1/rho_j
    [length^2/mass]."""
    d = particles.d
    pressure_term, inv_rho = particles.pressure_term, particles.inv_rho
    compact_first, compact_j = lists.compact_first, lists.compact_j
    work = lists.pair_work
    mass = model.mass
    n = d.shape[0]
    for i in range(n):
        rho = mass * d[i]
        p = eos_pressure(rho, model.p0, model.rho0, model.gamma)
        inv_rho[i] = 1.0 / rho
        pressure_term[i] = p * inv_rho[i] * inv_rho[i]
    for i in range(np.uint64(n)):
        pi_ = pressure_term[i]
        ri = inv_rho[i]
        for k in range(np.uint64(compact_first[i]), np.uint64(compact_first[i + 1])):
            j = compact_j[k]
            work[2, k] = pi_ + pressure_term[j]
            work[3, k] = ri
            work[4, k] = inv_rho[j]


#: the sums of the pair loop: the virials (conservative xx, xy, yy; dissipative xx, xy,
#: yx, yy) and D; in 3D two more, the virials' zz (conservative, dissipative)
N_SUMS = 8
#: the sums are kept in this many lanes (16 KiB, in the L1 cache), lane l summing the pairs
#: k with k mod SUM_LANES = l in order, and the lanes are added in order at the end: a
#: fixed order, which LLVM computes in vector registers of any width without changing a
#: bit, so that the results do not depend on how (or inside what) the loop was compiled
SUM_LANES = 256


@njit(cache=True, inline="always")
def _pair_terms(geometry, work, geometry_dz, work_z, k, m2, inv_h, h, w0, viscous, kernel,
                viscous_force):
    """Pair k's r_ij (dx, dy, dz), v_ij (dvx, dvy, dvz), its conservative force over r_ij
    (fc [mass/time^2]: F^C = fc r_ij) and F^diss (fdx, fdy, fdz) [mass length/time^2];
    the z parts None in 2D."""
    dx = geometry[0, k]
    dy = geometry[1, k]
    r = geometry[2, k]
    dz = at(geometry_dz, k)
    dvx = work[0, k]
    dvy = work[1, k]
    dvz = at(work_z, k)
    # 0 beyond h (a pair of the Verlet list): a select, not min(q, 1), which
    # would round r / h before 1 - r / h
    wr = kernel_dw_over_r(kernel, r * inv_h, w0, h) if r < h else 0.0
    fc = -m2 * work[2, k] * wr
    fdx, fdy, fdz = viscous_pair(viscous_force, viscous, wr, work[3, k], work[4, k],
                                 dx, dy, dz, r, dvx, dvy, dvz)
    return dx, dy, dz, dvx, dvy, dvz, fc, fdx, fdy, fdz


def _z_pair_forces(geometry, work, geometry_dz, work_z, n_pairs, m2, inv_h, h, w0, viscous,
                   lanes, kernel, viscous_force):
    """3D: F_ij^z of the first ``n_pairs`` pairs into row 5 of ``work``, and the zz parts
    of both virials into rows 8 and 9 of ``lanes`` (none if ``lanes`` is None); nothing in
    2D (``geometry_dz`` None); compiled code only."""
    raise NotImplementedError("_z_pair_forces is resolved at compile time in numba code")


@overload(_z_pair_forces, inline="always")
def _z_pair_forces_overload(geometry, work, geometry_dz, work_z, n_pairs, m2, inv_h, h, w0,
                            viscous, lanes, kernel, viscous_force):
    if dimension_of(geometry_dz) == 2:
        return (lambda geometry, work, geometry_dz, work_z, n_pairs, m2, inv_h, h, w0, viscous,
                lanes, kernel, viscous_force: None)
    if isinstance(lanes, types.NoneType):
        def z_forces(geometry, work, geometry_dz, work_z, n_pairs, m2, inv_h, h, w0, viscous,
                     lanes, kernel, viscous_force):
            for k in range(np.uint64(n_pairs)):
                _, _, dz, _, _, _, fc, _, _, fdz = _pair_terms(
                    geometry, work, geometry_dz, work_z, k, m2, inv_h, h, w0, viscous, kernel,
                    viscous_force)
                work[5, k] = fc * dz + fdz
        return z_forces

    def z_part(geometry, work, geometry_dz, work_z, n_pairs, m2, inv_h, h, w0, viscous,
               lanes, kernel, viscous_force):
        for start in range(np.uint64(0), np.uint64(n_pairs), np.uint64(SUM_LANES)):
            for lane in range(min(np.uint64(SUM_LANES), np.uint64(n_pairs) - start)):
                k = start + lane
                _, _, dz, _, _, _, fc, _, _, fdz = _pair_terms(
                    geometry, work, geometry_dz, work_z, k, m2, inv_h, h, w0, viscous, kernel,
                    viscous_force)
                work[5, k] = fc * dz + fdz
                lanes[8, lane] += fc * dz * dz
                lanes[9, lane] += dz * fdz
    return z_part


@njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def _pair_forces(geometry, work, geometry_dz, work_z, n_pairs, model, obs, kernel,
                 viscous_force):
    """F_ij (Eqs. 4 and 5) of the first ``n_pairs`` pairs into rows 0 and 1 of ``work``
    (over their v_ij; in 3D F_ij^z into its row 5, from v_ij^z in ``work_z`` and the
    pairs' dz in ``geometry_dz``; both None in 2D), and the virials and the dissipation
    rate into ``obs``.

    Every access is to the pair's own column or lane, so LLVM runs the loop in vector
    registers (see :data:`SUM_LANES`). It does so only while it has few arrays to prove
    apart: in 3D the z force and the zz virials are a loop of their own, before the main
    one overwrites v_ij (in one loop the pass took twice as long at N = 16^3).
    ``error_model="numpy"``: a division by r^2 = 0 (coincident particles) gives inf,
    which the health check reports, instead of a test and branch every pair.
    """
    mass, h, w0 = model.mass, model.h, model.w0
    m2 = mass * mass
    viscous = viscous_constants(viscous_force, model.eta0, m2, model.rho0, h, geometry_dz)
    inv_h = 1.0 / h
    lanes = np.zeros((N_SUMS + choose(geometry_dz, 0, 2), SUM_LANES))
    _z_pair_forces(geometry, work, geometry_dz, work_z, n_pairs, m2, inv_h, h, w0, viscous,
                   lanes, kernel, viscous_force)
    # unsigned indices: numba tests a signed index for a negative value (from the end)
    for start in range(np.uint64(0), np.uint64(n_pairs), np.uint64(SUM_LANES)):
        for lane in range(min(np.uint64(SUM_LANES), np.uint64(n_pairs) - start)):
            k = start + lane
            dx, dy, dz, dvx, dvy, dvz, fc, fdx, fdy, fdz = _pair_terms(
                geometry, work, geometry_dz, work_z, k, m2, inv_h, h, w0, viscous, kernel,
                viscous_force)
            work[0, k] = fc * dx + fdx
            work[1, k] = fc * dy + fdy
            lanes[0, lane] += fc * dx * dx
            lanes[1, lane] += fc * dx * dy
            lanes[2, lane] += fc * dy * dy
            lanes[3, lane] += dx * fdx
            lanes[4, lane] += dx * fdy
            lanes[5, lane] += dy * fdx
            lanes[6, lane] += dy * fdy
            lanes[7, lane] -= plus_product(dvx * fdx + dvy * fdy, dvz, fdz)
    for slot, row in ((WC_XX, 0), (WC_XY, 1), (WC_YY, 2), (WD_XX, 3), (WD_XY, 4), (WD_YX, 5),
                      (WD_YY, 6), (D, 7)):
        total = 0.0
        for lane in range(SUM_LANES):
            total += lanes[row, lane]
        obs[slot] += total
    for row in range(N_SUMS, lanes.shape[0]):  # 3D: the zz of both virials (WD_ZZ follows)
        total = 0.0
        for lane in range(SUM_LANES):
            total += lanes[row, lane]
        obs[WC_ZZ + row - N_SUMS] += total


@njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def _pair_forces_unsummed(geometry, work, geometry_dz, work_z, n_pairs, model, kernel,
                          viscous_force):
    """F_ij as :func:`_pair_forces` gives them, without its sums (about 40% of its loop):
    for a step whose stress is not summed. The same expressions, compiled apart, so LLVM
    may contract their multiply-adds otherwise: the forces agree to a few ulp."""
    mass, h, w0 = model.mass, model.h, model.w0
    m2 = mass * mass
    viscous = viscous_constants(viscous_force, model.eta0, m2, model.rho0, h, geometry_dz)
    inv_h = 1.0 / h
    _z_pair_forces(geometry, work, geometry_dz, work_z, n_pairs, m2, inv_h, h, w0, viscous,
                   None, kernel, viscous_force)
    for k in range(np.uint64(n_pairs)):
        dx, dy, _, _, _, _, fc, fdx, fdy, _ = _pair_terms(
            geometry, work, geometry_dz, work_z, k, m2, inv_h, h, w0, viscous, kernel,
            viscous_force)
        work[0, k] = fc * dx + fdx
        work[1, k] = fc * dy + fdy


def _z_force_row(pair_z, pair_work):
    """F_ij^z, row 5 of ``pair_work`` in 3D; None in 2D (``pair_z`` None); compiled code
    only."""
    raise NotImplementedError("_z_force_row is resolved at compile time in numba code")


@overload(_z_force_row, inline="always")
def _z_force_row_overload(pair_z, pair_work):
    if dimension_of(pair_z) == 2:
        return lambda pair_z, pair_work: None
    return lambda pair_z, pair_work: pair_work[5]


@njit(cache=True, fastmath=FASTMATH)
def _add_pair_forces(particles, lists):
    """Each pair's F_ij (rows 0 and 1 of ``lists.pair_work``, and its row 5 in 3D) added
    to i and subtracted from j: the forces [mass length/time^2] of the particles."""
    fx, fy, fz = particles.fx, particles.fy, particles.fz
    compact_first, compact_j = lists.compact_first, lists.compact_j
    pair_fx, pair_fy = lists.pair_work[0], lists.pair_work[1]
    pair_fz = _z_force_row(lists.pair_z, lists.pair_work)
    n = fx.shape[0]
    fx[:] = 0.0
    fy[:] = 0.0
    zero(fz)
    for i in range(np.uint64(n)):
        fxi = 0.0
        fyi = 0.0
        fzi = zero_like(fz)
        for k in range(np.uint64(compact_first[i]), np.uint64(compact_first[i + 1])):
            j = compact_j[k]
            fxi += pair_fx[k]
            fyi += pair_fy[k]
            fzi = plus(fzi, at(pair_fz, k))
            fx[j] -= pair_fx[k]
            fy[j] -= pair_fy[k]
            add_to(fz, j, product(-1.0, at(pair_fz, k)))  # F_ji = -F_ij, exactly
        fx[i] += fxi
        fy[i] += fyi
        add_to(fz, i, fzi)


@njit(cache=True)
def force_pass(particles, lists, model, obs, summed, kernel, viscous_force):
    """Pair forces into ``particles.fx``, ``fy`` [mass length/time^2]; virials into ``obs``
    if ``summed`` (else :func:`_pair_forces_unsummed`).

    ``kernel`` and ``viscous_force`` are names (:data:`sph.engine.kernel.KERNELS`,
    :data:`VISCOUS_FORCES`) as literal strings: each pair compiles to its own loop.
    ``particles.pressure_term`` and ``inv_rho`` are scratch (p/rho^2 and 1/rho). The pair
    velocities must be in rows 0 and 1 of ``lists.pair_work`` (:func:`pair_geometry` or
    :func:`pair_velocities`); the pass leaves F_ij there.

    Three loops, so that the arithmetic runs in vector registers: the particles' values
    gathered for each pair (:func:`_pair_inputs`), the pair forces and sums over
    contiguous columns (:func:`_pair_forces`), the forces scattered to the particles
    (:func:`_add_pair_forces`). In one loop, with the gathers and scatters inside, the
    arithmetic stays scalar and the pass takes about 1.5 times as long (N = 1024).
    """
    _pair_inputs(particles, lists, model)
    n_pairs = np.int64(lists.compact_first[particles.d.shape[0]])
    if summed:
        _pair_forces(lists.compact_geo, lists.pair_work, lists.compact_dz, lists.pair_z,
                     n_pairs, model, obs, kernel, viscous_force)
    else:
        _pair_forces_unsummed(lists.compact_geo, lists.pair_work, lists.compact_dz,
                              lists.pair_z, n_pairs, model, kernel, viscous_force)
    _add_pair_forces(particles, lists)
