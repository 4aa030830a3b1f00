"""SPH density, equation of state and pair forces, Eqs. (1) and (4)-(6).

Two passes over the Verlet list per force evaluation:

1. :func:`density_pass`: number density d_i = sum_k w(r_ik), self term
   included (Eq. 1), and a compact list of the pairs inside the support h with
   their geometry (dx, dy, r, image), so the second pass does no geometry.
2. :func:`force_pass`: p_i = p0 [(rho_i/rho0)^gamma - 1] (Eq. 6) with
   rho_i = m d_i, then for every pair once

   F_ij^cons = -m^2 (p_i/rho_i^2 + p_j/rho_j^2) w'_ij e_ij              (Eq. 4)
   F_ij^diss = (eta0 m^2 / 3) w'_ij / (rho_i rho_j r_ij)
               [4 (e_ij . v_ij) e_ij + 5 v_ij]                          (Eq. 5)

   added to i and subtracted from j (momentum is conserved pair by pair).
   v_ij includes the image velocity across the Lees-Edwards edge. Eq. (5) is
   one of the :data:`VISCOUS_FORCES`, all of the form
   (eta0 m^2 / c) w'_ij / (rho_i rho_j r_ij) [b (e_ij . v_ij) e_ij + a v_ij].

The same loop accumulates, split by force, the virial W^ab = sum_{i<j} r_ij^a F_ij^b
and the dissipation rate D = -sum_{i<j} v_ij . F_ij^diss >= 0, so the stress
split of Eq. (7) falls out of the force loop instead of being recomputed.
Layout of ``obs`` (summed into, so a caller can accumulate over steps): see
:data:`sph.engine.stress.OBSERVABLES`. Both passes take the particles, the pair
lists and the model as named tuples (:mod:`sph.engine.state`).
"""

import math
from typing import NamedTuple

import numpy as np
from numba import njit
from numba.extending import overload

from .box import separation
from .kernel import FASTMATH, kernel_dw_over_r, kernel_w, literal_choice
from .stress import WC_XX, WC_XY, WC_YY, WD_XX, WD_XY, WD_YX, WD_YY, D


class ViscousForce(NamedTuple):
    """F^diss = (eta0 m^2 / c) w' / (rho_i rho_j r) [b (e . v) e + a v]: its a, b, c.

    On the affine shear v_ij = shear_rate y_ij e_x of a uniform fluid, the
    continuum limit of the (A5) stress gives eta_diss / eta0 = (a + b/4) / (2c)
    for any normalised 2D kernel (the angles give pi a + pi b / 4, and
    int_0^h w' r^2 dr = -1/pi). The pair's friction rate is (a + b) / c times
    eta0 |w'| / (r m d_i d_j) (the largest eigenvalue of a I + b e e).
    """

    a: float
    b: float
    c: float


#: the dissipative pair forces by the name a config or a file gives; the first is the default
VISCOUS_FORCES = {
    # the paper's Eq. (5): Espanol & Revenga's form with the 2D coefficients -> eta0
    "espanol-revenga": ViscousForce(5.0, 4.0, 3.0),
    # the 3D coefficients used in 2D, 5/3 [v + (e . v) e] (LAMMPS sdpd/taitwater/isothermal,
    # zeta = 0) -> 25/24 eta0
    "espanol-revenga-3d": ViscousForce(5.0, 5.0, 3.0),
    # Morris, Fox & Zhu (1997), 2 eta0 m^2 w' v / (rho_i rho_j r) -> eta0
    "morris": ViscousForce(2.0, 0.0, 1.0),
}


def viscous_coefficients(viscous_force):
    """(a, b, c) of the viscous force named ``viscous_force``; compiled code only."""
    raise NotImplementedError("viscous_coefficients is resolved at compile time in numba code")


@overload(viscous_coefficients, inline="always")
def _viscous_coefficients(viscous_force):
    a, b, c = literal_choice(viscous_force, VISCOUS_FORCES, "viscous force")
    return lambda viscous_force: (a, b, c)  # constants: folded into the loop


@njit(cache=True, inline="always")
def eos_pressure(rho, p0, rho0, gamma):
    """p = p0 [(rho/rho0)^gamma - 1] [mass/time^2], Eq. (6)."""
    return p0 * ((rho / rho0) ** gamma - 1.0)


@njit(cache=True, fastmath=FASTMATH)
def density_pass(particles, lists, model, offset, kernel):
    """Number densities into ``particles.d``; the pairs with r < h into the compact list.

    Input and output lists are compressed rows (see
    :func:`sph.engine.neighbours.build_pairs`); ``compact_geo`` rows are dx, dy,
    r and the image sign s. Branch-free: every listed pair is written, and the
    write position advances only when r < h. ``kernel`` is the kernel's name as a
    literal string (:mod:`sph.engine.kernel`). Returns the number of pairs inside h.
    """
    x, y, d = particles.x, particles.y, particles.d
    first, neighbours = lists.first, lists.neighbours
    compact_first, compact_j, compact_geo = lists.compact_first, lists.compact_j, lists.compact_geo
    box_length, h, w0 = model.box_length, model.h, model.w0
    n = x.shape[0]
    for i in range(n):
        d[i] = kernel_w(kernel, 0.0, w0)
    h2 = h * h
    inv_h = 1.0 / h
    n_compact = np.uint64(0)
    for i in range(np.uint64(n)):
        compact_first[i] = n_compact
        xi = x[i]
        yi = y[i]
        di = 0.0
        for k in range(np.uint64(first[i]), np.uint64(first[i + 1])):
            j = neighbours[k]
            dx, dy, s = separation(xi, yi, x[j], y[j], box_length, offset)
            r2 = dx * dx + dy * dy
            r = math.sqrt(r2)
            w = kernel_w(kernel, min(r * inv_h, 1.0), w0)
            di += w
            d[j] += w
            compact_j[n_compact] = j
            compact_geo[0, n_compact] = dx
            compact_geo[1, n_compact] = dy
            compact_geo[2, n_compact] = r
            compact_geo[3, n_compact] = s
            n_compact += np.uint64(r2 < h2)
        d[i] += di
    compact_first[n] = n_compact
    return n_compact


@njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def force_pass(particles, lists, model, obs, kernel, viscous_force):
    """Pair forces into ``particles.fx``, ``fy`` [mass length/time^2]; virials into ``obs``.

    ``kernel`` and ``viscous_force`` are names (:data:`sph.engine.kernel.KERNELS`,
    :data:`VISCOUS_FORCES`) as literal strings: each pair compiles to its own loop.
    ``particles.pressure_term`` and ``inv_rho`` are scratch (p/rho^2 and 1/rho).
    ``error_model="numpy"``: a division by r^2 = 0 (coincident particles) gives
    inf, which the health check reports, instead of a test and branch every pair.
    """
    vx, vy, d, fx, fy = particles.vx, particles.vy, particles.d, particles.fx, particles.fy
    pressure_term, inv_rho = particles.pressure_term, particles.inv_rho
    compact_first, compact_j, compact_geo = lists.compact_first, lists.compact_j, lists.compact_geo
    mass, h, w0 = model.mass, model.h, model.w0
    image_vx = model.shear_rate * model.box_length
    n = d.shape[0]
    for i in range(n):
        rho = mass * d[i]
        p = eos_pressure(rho, model.p0, model.rho0, model.gamma)
        inv_rho[i] = 1.0 / rho
        pressure_term[i] = p * inv_rho[i] * inv_rho[i]
        fx[i] = 0.0
        fy[i] = 0.0
    m2 = mass * mass
    viscous_a, viscous_b, viscous_c = viscous_coefficients(viscous_force)
    diss = model.eta0 * m2 / viscous_c
    inv_h = 1.0 / h
    wc_xx = 0.0
    wc_xy = 0.0
    wc_yy = 0.0
    wd_xx = 0.0
    wd_xy = 0.0
    wd_yx = 0.0
    wd_yy = 0.0
    dissipation = 0.0
    for i in range(np.uint64(n)):
        vxi = vx[i]
        vyi = vy[i]
        pi_ = pressure_term[i]
        ri = inv_rho[i]
        fxi = 0.0
        fyi = 0.0
        for k in range(np.uint64(compact_first[i]), np.uint64(compact_first[i + 1])):
            j = compact_j[k]
            dx = compact_geo[0, k]
            dy = compact_geo[1, k]
            r = compact_geo[2, k]
            s = compact_geo[3, k]
            wr = kernel_dw_over_r(kernel, r * inv_h, w0, h)
            dvx = vxi - vx[j] - s * image_vx
            dvy = vyi - vy[j]
            fc = -m2 * (pi_ + pressure_term[j]) * wr
            fd = diss * wr * ri * inv_rho[j]
            along = viscous_b * (dx * dvx + dy * dvy) / (r * r)
            fdx = fd * (along * dx + viscous_a * dvx)
            fdy = fd * (along * dy + viscous_a * dvy)
            fpx = fc * dx + fdx
            fpy = fc * dy + fdy
            fxi += fpx
            fyi += fpy
            fx[j] -= fpx
            fy[j] -= fpy
            wc_xx += fc * dx * dx
            wc_xy += fc * dx * dy
            wc_yy += fc * dy * dy
            wd_xx += dx * fdx
            wd_xy += dx * fdy
            wd_yx += dy * fdx
            wd_yy += dy * fdy
            dissipation -= dvx * fdx + dvy * fdy
        fx[i] += fxi
        fy[i] += fyi
    obs[WC_XX] += wc_xx
    obs[WC_XY] += wc_xy
    obs[WC_YY] += wc_yy
    obs[WD_XX] += wd_xx
    obs[WD_XY] += wd_xy
    obs[WD_YX] += wd_yx
    obs[WD_YY] += wd_yy
    obs[D] += dissipation
