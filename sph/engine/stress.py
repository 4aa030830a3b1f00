"""The pressure tensor split into kinetic, potential and dissipative parts, Eq. (7).

P^ab = (1/V) [ sum_i m c_i^a c_i^b + sum_{i<j} F_ij^a r_ij^b ],

with the peculiar velocity c_i = v_i - (shear_rate (y_i - L/2), 0). The pair
term is in the ordering of the Appendix, Eq. (A5): P^xy is the flux of
x momentum across planes of constant y, sum_{i<j} F_ij^x y_ij. The dissipative
force (Eq. 5) is not central, so its virial is not symmetric: the other
ordering, sum x_ij F_ij^y, gives eta0/6 instead of eta0 in the continuum limit
and is kept only as ``P_xy_diss_transposed`` to pin the convention down.

Shear viscosity: eta = -<P_xy> / shear_rate (Eq. 8).

The force loop and :func:`accumulate_kinetic` sum raw tensors into one array
``obs``; :func:`observables` turns a window mean of it into named quantities.
"""

import numpy as np
from numba import njit

from .kernel import FASTMATH

#: Slots of the raw observable array: kinetic sum_i c^a c^b (no mass), conservative
#: virial sum r^a F^b (symmetric), dissipative virial, dissipation rate, sum_i d_i.
OBSERVABLES = (
    "K_xx", "K_xy", "K_yy",
    "Wc_xx", "Wc_xy", "Wc_yy",
    "Wd_xx", "Wd_xy", "Wd_yx", "Wd_yy",
    "D", "sum_d",
)
N_OBSERVABLES = len(OBSERVABLES)


@njit(cache=True, fastmath=FASTMATH)
def accumulate_kinetic(y, vx, vy, d, shear_rate, box_length, obs):
    """Add sum_i c^a c^b over the peculiar velocities, and sum_i d_i, to ``obs``."""
    kxx = 0.0
    kxy = 0.0
    kyy = 0.0
    sd = 0.0
    half = 0.5 * box_length
    for i in range(y.shape[0]):
        cx = vx[i] - shear_rate * (y[i] - half)
        cy = vy[i]
        kxx += cx * cx
        kxy += cx * cy
        kyy += cy * cy
        sd += d[i]
    obs[0] += kxx
    obs[1] += kxy
    obs[2] += kyy
    obs[11] += sd


def observables(obs_mean: np.ndarray, mass: float, volume: float, n_particles: int) -> dict:
    """Named physical quantities from a (window mean of the) raw ``obs`` array.

    Returns P_xy_kin, P_xy_pot, P_xy_diss, P_xy_diss_transposed [force/length],
    pressure (mean normal stress, all parts), kinetic_energy (peculiar),
    dissipation [energy/time] and rho_mean [mass/length^2].
    """
    o = dict(zip(OBSERVABLES, obs_mean))
    kin = mass * np.array([[o["K_xx"], o["K_xy"]], [o["K_xy"], o["K_yy"]]])
    pot = np.array([[o["Wc_xx"], o["Wc_xy"]], [o["Wc_xy"], o["Wc_yy"]]])
    # W^ab = sum r^a F^b, so the (A5) ordering F^a r^b is its transpose.
    diss = np.array([[o["Wd_xx"], o["Wd_yx"]], [o["Wd_xy"], o["Wd_yy"]]])
    total = (kin + pot + diss) / volume
    return {
        "P_xy_kin": kin[0, 1] / volume,
        "P_xy_pot": pot[0, 1] / volume,
        "P_xy_diss": diss[0, 1] / volume,
        "P_xy_diss_transposed": diss[1, 0] / volume,
        "pressure": 0.5 * (total[0, 0] + total[1, 1]),
        "kinetic_energy": 0.5 * (kin[0, 0] + kin[1, 1]),
        "dissipation": o["D"],
        "rho_mean": mass * o["sum_d"] / n_particles,
    }
