"""The pressure tensor split into kinetic, potential and dissipative parts, Eq. (7).

P^ab = (1/V) [ sum_i m c_i^a c_i^b + sum_{i<j} F_ij^a r_ij^b ],

with the peculiar velocity c_i = v_i - (shear_rate (y_i - L/2), 0[, 0]). The pair
term is in the ordering of the Appendix, Eq. (A5): P^xy is the flux of
x momentum across planes of constant y, sum_{i<j} F_ij^x y_ij. The dissipative
force (Eq. 5) is not central, so its virial is not symmetric: the other
ordering, sum x_ij F_ij^y, gives eta0/6 instead of eta0 in the continuum limit
and is kept only as ``P_xy_diss_transposed`` to pin the convention down.

Shear viscosity: eta = -<P_xy> / shear_rate (Eq. 8).

The force loop and :func:`accumulate_kinetic` sum raw tensors into one array
``obs`` (slots :data:`OBSERVABLES`); :func:`observables` turns a window mean of
it into the named quantities of a series (:mod:`sph.data.contract`).
"""

import numpy as np
from numba import njit

from .box import streaming_velocity
from .kernel import FASTMATH
from .zaxis import at, plus_product

#: Slots of the raw observable array (module constants: compile-time constants in the
#: loops): kinetic sum_i c^a c^b (no mass), conservative virial sum r^a F^b
#: (symmetric), dissipative virial, dissipation rate D, sum_i d_i; then the zz parts,
#: 0 in 2D, for the pressure and the kinetic energy in 3D.
OBSERVABLES = (
    "K_xx", "K_xy", "K_yy",
    "Wc_xx", "Wc_xy", "Wc_yy",
    "Wd_xx", "Wd_xy", "Wd_yx", "Wd_yy",
    "D", "sum_d",
    "Wc_zz", "Wd_zz", "K_zz",
)
(K_XX, K_XY, K_YY, WC_XX, WC_XY, WC_YY, WD_XX, WD_XY, WD_YX, WD_YY, D,
 SUM_D, WC_ZZ, WD_ZZ, K_ZZ) = range(len(OBSERVABLES))
N_OBSERVABLES = len(OBSERVABLES)


@njit(cache=True, fastmath=FASTMATH)
def accumulate_kinetic(particles, model, obs):
    """Add sum_i c^a c^b over the peculiar velocities, and sum_i d_i, to ``obs``."""
    y, vx, vy, vz, d = particles.y, particles.vx, particles.vy, particles.vz, particles.d
    kxx = 0.0
    kxy = 0.0
    kyy = 0.0
    kzz = 0.0
    sd = 0.0
    for i in range(y.shape[0]):
        cx = vx[i] - streaming_velocity(y[i], model.shear_rate, model.box_length)
        cy = vy[i]
        cz = at(vz, i)
        kxx += cx * cx
        kxy += cx * cy
        kyy += cy * cy
        kzz = plus_product(kzz, cz, cz)
        sd += d[i]
    obs[K_XX] += kxx
    obs[K_XY] += kxy
    obs[K_YY] += kyy
    obs[K_ZZ] += kzz
    obs[SUM_D] += sd


def observables(obs_mean: np.ndarray, mass: float, volume: float, n_particles: int,
                dimension: int = 2) -> dict:
    """Named physical quantities from a (window mean of the) raw ``obs`` array.

    Returns P_xy_kin, P_xy_pot, P_xy_diss, P_xy_diss_transposed [force/length^(D-1)],
    pressure (mean normal stress, all parts), kinetic_energy (peculiar),
    dissipation [energy/time] and rho_mean [mass/length^D].
    """
    o = obs_mean
    kxx, kxy, kyy = mass * o[K_XX], mass * o[K_XY], mass * o[K_YY]
    # W^ab = sum r^a F^b, so the (A5) ordering F^a r^b is its transpose: P_xy_diss is Wd_yx
    total_xx = (kxx + o[WC_XX] + o[WD_XX]) / volume
    total_yy = (kyy + o[WC_YY] + o[WD_YY]) / volume
    normal = 0.5 * (total_xx + total_yy)
    kinetic_energy = 0.5 * (kxx + kyy)
    if dimension == 3:
        total_zz = (mass * o[K_ZZ] + o[WC_ZZ] + o[WD_ZZ]) / volume
        normal = (total_xx + total_yy + total_zz) / 3.0
        kinetic_energy += 0.5 * mass * o[K_ZZ]
    return {
        "P_xy_kin": kxy / volume,
        "P_xy_pot": o[WC_XY] / volume,
        "P_xy_diss": o[WD_YX] / volume,
        "P_xy_diss_transposed": o[WD_XY] / volume,
        "pressure": normal,
        "kinetic_energy": kinetic_energy,
        "dissipation": o[D],
        "rho_mean": mass * o[SUM_D] / n_particles,
    }
