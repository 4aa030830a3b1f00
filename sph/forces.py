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
   v_ij includes the image velocity across the Lees-Edwards edge.

The same loop accumulates, split by force, the virial W^ab = sum_{i<j} r_ij^a F_ij^b
and the dissipation rate D = -sum_{i<j} v_ij . F_ij^diss >= 0, so the stress
split of Eq. (7) falls out of the force loop instead of being recomputed.
Layout of ``obs`` (summed into, so a caller can accumulate over steps): see
:data:`sph.stress.OBSERVABLES`.
"""

import math

from numba import njit

from .box import separation


@njit(cache=True, fastmath=True)
def density_pass(x, y, pairs, n_pairs, box_length, offset, h, w0, d, compact_ij, compact_geo):
    """Number densities into ``d``; returns the number of pairs with r < h.

    ``compact_ij`` (2 x capacity, uint32) and ``compact_geo`` (4 x capacity:
    dx, dy, r, image sign) receive those pairs; capacity >= n_pairs.
    """
    n = x.shape[0]
    for i in range(n):
        d[i] = w0
    h2 = h * h
    inv_h = 1.0 / h
    n_compact = 0
    for k in range(n_pairs):
        i = pairs[0, k]
        j = pairs[1, k]
        dx, dy, s = separation(x[i], y[i], x[j], y[j], box_length, offset)
        r2 = dx * dx + dy * dy
        if r2 < h2:
            r = math.sqrt(r2)
            q = r * inv_h
            omq = 1.0 - q
            w = w0 * (1.0 + 3.0 * q) * omq * omq * omq
            d[i] += w
            d[j] += w
            compact_ij[0, n_compact] = i
            compact_ij[1, n_compact] = j
            compact_geo[0, n_compact] = dx
            compact_geo[1, n_compact] = dy
            compact_geo[2, n_compact] = r
            compact_geo[3, n_compact] = s
            n_compact += 1
    return n_compact


@njit(cache=True, fastmath=True)
def force_pass(
    vx, vy, d, n_compact, compact_ij, compact_geo,
    mass, h, w0, p0, rho0, gamma, eta0, image_vx,
    fx, fy, pressure_term, inv_rho, obs,
):
    """Pair forces into ``fx``, ``fy`` [mass length/time^2]; virials into ``obs``.

    ``pressure_term`` and ``inv_rho`` are scratch arrays (p/rho^2 and 1/rho).
    """
    n = d.shape[0]
    for i in range(n):
        rho = mass * d[i]
        p = p0 * ((rho / rho0) ** gamma - 1.0)
        inv_rho[i] = 1.0 / rho
        pressure_term[i] = p * inv_rho[i] * inv_rho[i]
        fx[i] = 0.0
        fy[i] = 0.0
    m2 = mass * mass
    dw_over_r = -12.0 * w0 / (h * h)  # times (1 - q)^2
    diss = eta0 * m2 / 3.0
    inv_h = 1.0 / h
    wc_xx = 0.0
    wc_xy = 0.0
    wc_yy = 0.0
    wd_xx = 0.0
    wd_xy = 0.0
    wd_yx = 0.0
    wd_yy = 0.0
    dissipation = 0.0
    for k in range(n_compact):
        i = compact_ij[0, k]
        j = compact_ij[1, k]
        dx = compact_geo[0, k]
        dy = compact_geo[1, k]
        r = compact_geo[2, k]
        s = compact_geo[3, k]
        omq = 1.0 - r * inv_h
        wr = dw_over_r * omq * omq
        dvx = vx[i] - vx[j] - s * image_vx
        dvy = vy[i] - vy[j]
        fc = -m2 * (pressure_term[i] + pressure_term[j]) * wr
        fd = diss * wr * inv_rho[i] * inv_rho[j]
        along = 4.0 * (dx * dvx + dy * dvy) / (r * r)
        fdx = fd * (along * dx + 5.0 * dvx)
        fdy = fd * (along * dy + 5.0 * dvy)
        fpx = fc * dx + fdx
        fpy = fc * dy + fdy
        fx[i] += fpx
        fy[i] += fpy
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
    obs[3] += wc_xx
    obs[4] += wc_xy
    obs[5] += wc_yy
    obs[6] += wd_xx
    obs[7] += wd_xy
    obs[8] += wd_yx
    obs[9] += wd_yy
    obs[10] += dissipation
