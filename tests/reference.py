"""Brute-force numpy reference of the SPH model: every pair, every image.

Independent of the engine's geometry (no minimum-image shortcut, no cell or
Verlet list): for each pair the nearest of the nine Lees-Edwards images (27 in 3D)
is found by trying them all. O(N^2); for tests on small systems only. The kernels
take the dimension, with their textbook normalisations in 2D and 3D.
"""

import numpy as np


def lucy(r, h, dimension=2):
    """Lucy (1977) w and dw/dr of support h, as in the paper's Eq. (2)."""
    w0 = 5.0 / (np.pi * h * h) if dimension == 2 else 105.0 / (16.0 * np.pi * h**3)
    q = np.minimum(r / h, 1.0)
    return w0 * (1 + 3 * q) * (1 - q) ** 3, -12.0 * w0 * (r / h**2) * (1 - q) ** 2


def cubic(r, h, dimension=2):
    """M4 cubic spline in its textbook piecewise form, smoothing length h/2."""
    hs = h / 2
    s = np.asarray(r) / hs
    sigma = 10.0 / (7.0 * np.pi * hs * hs) if dimension == 2 else 1.0 / (np.pi * hs**3)
    w = np.where(s < 1, 1 - 1.5 * s**2 + 0.75 * s**3, np.where(s < 2, 0.25 * (2 - s) ** 3, 0.0))
    dw = np.where(s < 1, -3 * s + 2.25 * s**2, np.where(s < 2, -0.75 * (2 - s) ** 2, 0.0))
    return sigma * w, sigma / hs * dw


def quintic(r, h, dimension=2):
    """M6 quintic spline (Morris et al. 1997) as a sum of truncated powers, smoothing
    length h/3."""
    hs = h / 3
    s = np.asarray(r) / hs
    sigma = 7.0 / (478.0 * np.pi * hs * hs) if dimension == 2 else 1.0 / (120.0 * np.pi * hs**3)
    w = sum(c * np.where(s < a, (a - s) ** 5, 0.0) for a, c in ((3, 1), (2, -6), (1, 15)))
    dw = sum(-5 * c * np.where(s < a, (a - s) ** 4, 0.0) for a, c in ((3, 1), (2, -6), (1, 15)))
    return sigma * w, sigma / hs * dw


def wendland_c2(r, h, dimension=2):
    """Wendland C2 (Dehnen & Aly 2012, Table 1), support h."""
    q = np.minimum(np.asarray(r) / h, 1.0)
    w0 = 7.0 / (np.pi * h * h) if dimension == 2 else 21.0 / (2.0 * np.pi * h**3)
    return w0 * (1 - q) ** 4 * (1 + 4 * q), -20.0 * w0 / h * q * (1 - q) ** 3


def quadric(r, h, dimension=2):
    """The quadric kernel of LAMMPS's sph/rhosum: 5/(pi h^2) (1 - r^2/h^2)^4 in 2D,
    3465/(512 pi h^3) in 3D."""
    q = np.minimum(np.asarray(r) / h, 1.0)
    w0 = 5.0 / (np.pi * h * h) if dimension == 2 else 3465.0 / (512.0 * np.pi * h**3)
    return w0 * (1 - q * q) ** 4, -8.0 * w0 / h * q * (1 - q * q) ** 3


KERNELS = {"lucy": lucy, "cubic": cubic, "quintic": quintic, "wendland-c2": wendland_c2,
           "quadric": quadric}

#: dissipative forces eta0 m^2 w'/(rho_i rho_j r) [along (e . v) e + plain v], by name and
#: dimension: the paper's Eq. (5) (4/3, 5/3) in 2D; Espanol & Revenga's 3D coefficients,
#: 5/3 [v + (e . v) e] (PRE 67, 026705, 2003, zero bulk viscosity); Morris et al. (1997), 2 v
VISCOUS = {2: {"espanol-revenga": (4 / 3, 5 / 3), "espanol-revenga-3d": (5 / 3, 5 / 3),
               "morris": (0.0, 2.0)},
           3: {"espanol-revenga": (5 / 3, 5 / 3), "espanol-revenga-3d": (5 / 3, 5 / 3),
               "morris": (0.0, 2.0)}}
#: Monaghan's artificial viscosity (Monaghan 1992): epsilon h^2 = 0.01 h^2 (h the support,
#: as in LAMMPS's sph/taitwater), and alpha = ALPHA_ETA0 eta0 / (rho0 c_s h) for eta0, by
#: dimension
ARTIFICIAL_EPSILON = 0.01
ALPHA_ETA0 = {2: 16.0, 3: 20.0}


def monaghan_force(p, eta0, rho_i, rho_j, dw, r, e, dv, dimension=2):
    """F_i (its components along ``e``) = -m^2 Pi_ij grad_i W, Pi_ij = -alpha c_s mu_ij /
    rho_bar, mu_ij = h (v . r) / (r^2 + epsilon h^2) where v . r < 0 (approaching), else 0."""
    alpha = ALPHA_ETA0[dimension] * eta0 / (p.rho0 * p.c_s * p.h)
    vr = sum(ea * dva for ea, dva in zip(e, dv)) * r
    mu = np.where(vr < 0, p.h * vr / (r * r + ARTIFICIAL_EPSILON * p.h**2), 0.0)
    pi_ij = -alpha * p.c_s * mu / (0.5 * (rho_i + rho_j))
    return [-p.mass**2 * pi_ij * dw * ea for ea in e]


def continuum_eta_diss(viscous_force, kernel, dimension=2):
    """eta_diss / eta0 of a viscous force on the affine shear of a uniform fluid in the
    continuum limit, in the (A5) ordering sum y F^x and in the other, sum x F^y.

    With v_ij = shear_rate y e_x, sum_j y F^x -> n int d^Dr (eta0 m^2 / rho^2) (w'/r)
    (along x^2 y^2 / r^2 + plain y^2): the angular means <u_y^2> = 1/D and
    <u_x^2 u_y^2> = 1/(D (D + 2)) and int w' r d^Dr = -D for any normalised kernel give
    (plain + along/(D + 2)) / 2; sum x F^y gives along / (2 (D + 2)). The artificial
    viscosity is the along term alone, with along = 4 (D + 2) (its alpha), on the
    approaching half of the angles (x y < 0): 1 in both orderings, times the share of
    int w' r^D dr that the regularisation r^2 / (r^2 + epsilon h^2) keeps (by quadrature
    of the textbook kernel)."""
    if viscous_force in VISCOUS[dimension]:
        along, plain = VISCOUS[dimension][viscous_force]
        return (plain + along / (dimension + 2)) / 2, along / (2 * (dimension + 2))
    r = np.linspace(0.0, 1.0, 200_001)
    dw = KERNELS[kernel](r, 1.0, dimension)[1]
    kept = np.trapezoid(dw * r**dimension * r**2 / (r**2 + ARTIFICIAL_EPSILON), r)
    share = kept / np.trapezoid(dw * r**dimension, r)
    return share, share


def pair_geometry(x, y, vx, vy, L, shear_rate, offset, z=None, vz=None):
    """r_ij and v_ij (i < j) to the nearest image of j, trying all nine (27 with z):
    i, j, dx, dy, dvx, dvy, r, and dz, dvz after them with z."""
    i, j = np.triu_indices(len(x), k=1)
    best = None
    for sz in ((-1, 0, 1) if z is not None else (0,)):
        for sy in (-1, 0, 1):
            for sx in (-1, 0, 1):
                dx = x[i] - (x[j] + sy * offset + sx * L)
                dy = y[i] - (y[j] + sy * L)
                dz = z[i] - (z[j] + sz * L) if z is not None else 0.0 * dx
                dvx = vx[i] - (vx[j] + sy * shear_rate * L)
                r2 = dx * dx + dy * dy + dz * dz
                if best is None:
                    best = [r2, dx, dy, dz, dvx]
                else:
                    closer = r2 < best[0]
                    for k, v in enumerate((r2, dx, dy, dz, dvx)):
                        best[k] = np.where(closer, v, best[k])
    r2, dx, dy, dz, dvx = best
    geometry = (i, j, dx, dy, dvx, vy[i] - vy[j], np.sqrt(r2))
    return geometry if z is None else (*geometry, dz, vz[i] - vz[j])


def continuity_rate(params, x, y, vx, vy, shear_rate, offset):
    """The summation density's rate dd_i/dt = sum_j w'(r_ij) (r_ij . v_ij) / r_ij
    [1/(length^2 time)], the continuity equation's right-hand side."""
    p = params
    i, j, dx, dy, dvx, dvy, r = pair_geometry(x, y, vx, vy, p.box_length, shear_rate, offset)
    inside = r < p.h
    dw = KERNELS[p.kernel](r[inside], p.h)[1]
    pair = dw / r[inside] * (dx[inside] * dvx[inside] + dy[inside] * dvy[inside])
    rate = np.zeros(len(x))
    np.add.at(rate, i[inside], pair)
    np.add.at(rate, j[inside], pair)
    return rate


def forces(params, x, y, vx, vy, eta0, shear_rate, offset, d=None, z=None, vz=None):
    """Densities (summed, or ``d`` as given), pair forces summed per particle (fx, fy, and
    fz with z), and the virial tensors (D x D)."""
    p = params
    dimension = 2 if z is None else 3
    i, j, dx, dy, dvx, dvy, r, *dz_dvz = pair_geometry(x, y, vx, vy, p.box_length, shear_rate,
                                                       offset, z, vz)
    inside = r < p.h
    i, j, r = i[inside], j[inside], r[inside]
    dr = [a[inside] for a in (dx, dy, *dz_dvz[:1])]
    dv = [a[inside] for a in (dvx, dvy, *dz_dvz[1:])]
    kernel = KERNELS[p.kernel]
    w, dw = kernel(r, p.h, dimension)
    n = len(x)
    if d is None:
        d = np.full(n, kernel(np.zeros(1), p.h, dimension)[0][0])
        np.add.at(d, i, w)
        np.add.at(d, j, w)
    rho = p.mass * d
    pressure = p.p0 * ((rho / p.rho0) ** p.gamma - 1)
    e = [a / r for a in dr]
    fc = -p.mass**2 * (pressure[i] / rho[i] ** 2 + pressure[j] / rho[j] ** 2) * dw
    if p.viscous_force in VISCOUS[dimension]:
        ev = sum(ea * dva for ea, dva in zip(e, dv))
        along, plain = VISCOUS[dimension][p.viscous_force]
        fd = eta0 * p.mass**2 * dw / (rho[i] * rho[j] * r)
        f_diss = [fd * (along * ev * ea + plain * dva) for ea, dva in zip(e, dv)]
    else:
        f_diss = monaghan_force(p, eta0, rho[i], rho[j], dw, r, e, dv, dimension)
    out = {}
    for name, ea, fda in zip(("fx", "fy", "fz"), e, f_diss):
        out[name] = np.zeros(n)
        np.add.at(out[name], i, fc * ea + fda)
        np.add.at(out[name], j, -(fc * ea + fda))
    # virial W^ab = sum r^a F^b, per force
    cons = np.array([[np.sum(ra * fc * eb) for eb in e] for ra in dr])
    diss = np.array([[np.sum(ra * fdb) for fdb in f_diss] for ra in dr])
    dissipation = -np.sum(sum(dva * fda for dva, fda in zip(dv, f_diss)))
    return {"d": d, **out, "W_cons": cons, "W_diss": diss,
            "dissipation": dissipation, "pairs": (i, j)}
