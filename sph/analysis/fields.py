"""Fields of a snapshot (the paper's Fig. 4): the SPH vorticity of each particle, and how
the magnitude of the acceleration goes with the density and with the vorticity.

The paper "tried to correlate a(x, y) with the vorticity field ... but without success.
Rather, strong correlation was found between a and the density field". Here that is a
rank (Spearman) correlation over the particles of each snapshot, averaged over the
snapshots after the sample cut, with the spread over snapshots as its error.
"""

import math

import numpy as np
from numba import literally, njit

from ..engine.box import image_offset, separation
from ..engine.kernel import kernel_dw_over_r, kernel_w0


@njit(cache=True)
def _vorticity(x, y, cx, cy, rho, mass, h, w0, box_length, offset, kernel):
    """omega_i = sum_j (m / rho_j) [(c_j - c_i) x grad_i w_ij]_z over all pairs inside h
    [1/time], with the Lees-Edwards minimum image; the peculiar velocity of a copy across
    the sheared boundary is that of the particle (the image's velocity and position shift
    cancel), so it needs no shift. The kernel is named by a literal string, as the
    engine's loops name theirs (a function passed in would be compiled again in every
    process: its type does not key the cache)."""
    literally(kernel)
    n = x.size
    omega = np.zeros(n)
    for i in range(n):
        for j in range(i + 1, n):
            dx, dy, _ = separation(x[i], y[i], x[j], y[j], box_length, offset)
            r = math.sqrt(dx * dx + dy * dy)
            if r >= h:
                continue
            g = kernel_dw_over_r(kernel, r / h, w0, h)  # grad_i w_ij = g (dx, dy)
            dvx, dvy = cx[j] - cx[i], cy[j] - cy[i]
            curl = dvy * g * dx - dvx * g * dy  # the pair's term, seen from i
            omega[i] += mass / rho[j] * curl
            omega[j] += mass / rho[i] * curl  # from j: both the difference and grad flip
    return omega


def vorticity(x, y, cx, cy, rho, *, mass: float, h: float, kernel: str, box_length: float,
              shear_rate: float, time: float) -> np.ndarray:
    """The SPH vorticity of the peculiar velocity at each particle [1/time] (the imposed
    shear adds the constant -shear_rate)."""
    # fresh float64 arrays and Python floats: the compiled version depends on the argument
    # types only, so that the warm-up's compile serves every later call
    arrays = (np.array(v, dtype=np.float64, order="C", copy=True) for v in (x, y, cx, cy, rho))
    return _vorticity(*arrays, float(mass), float(h), float(kernel_w0(kernel, h)),
                      float(box_length), float(image_offset(shear_rate, box_length, time)),
                      str(kernel))


def accel_correlations(series, after: float) -> dict[str, tuple[float, float]]:
    """Spearman correlation of |a| with rho and with |omega| over the particles of each
    snapshot later than ``after``: {"accel_rho_correlation": (mean, stderr),
    "accel_vorticity_correlation": ...} over the snapshots (NaN without two)."""
    names = ("accel_rho_correlation", "accel_vorticity_correlation")
    if "snapshot_time" not in series.coords:
        return {n: (math.nan, math.nan) for n in names}
    from scipy.stats import spearmanr  # 0.7 s to import: only for runs with snapshots
    a = series.attrs
    mass = float(a["rho0"]) * float(a["box_length"]) ** 2 / int(a["n_particles"])
    found = {n: [] for n in names}
    for k, t in enumerate(series["snapshot_time"].values):
        if t <= after * (1 + 1e-12):
            continue
        f = {name: series[f"snapshot_{name}"].values[k] for name in
             ("x", "y", "cx", "cy", "ax", "ay", "rho")}
        magnitude = np.hypot(f["ax"], f["ay"])
        omega = vorticity(f["x"], f["y"], f["cx"], f["cy"], f["rho"], mass=mass,
                          h=float(a["h"]), kernel=str(a["kernel"]),
                          box_length=float(a["box_length"]),
                          shear_rate=float(a["shear_rate"]), time=float(t))
        found[names[0]].append(spearmanr(magnitude, f["rho"])[0])
        found[names[1]].append(spearmanr(magnitude, np.abs(omega))[0])
    return {n: ((float(np.mean(v)), float(np.std(v, ddof=1) / math.sqrt(len(v))))
                if len(v) >= 2 else (math.nan, math.nan)) for n, v in found.items()}
