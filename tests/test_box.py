"""Lees-Edwards geometry: minimum image, wrap, and an affinely sheared lattice."""

import numpy as np
import pytest

import sph
from sph.engine.box import separation, wrap
from sph.engine.stress import observables

from .conftest import affine_lattice
from .reference import pair_geometry


@pytest.mark.parametrize("offset", [0.0, 0.13, 0.5, 0.91])
def test_minimum_image_agrees_with_search_over_all_images(offset):
    """separation() picks the nearest of the nine images whenever that image is
    closer than L/2 (all that pairs inside the support need); exact arithmetic
    on the same numbers, so agreement to 1e-12."""
    rng = np.random.default_rng(3)
    x, y = rng.uniform(0, 1, (2, 300))
    v = np.zeros(300)
    i, j, dx, dy, dvx, _, r = pair_geometry(x, y, v, v, 1.0, 1.0, offset)
    near = r < 0.5
    for a, b, ex, ey, edv in zip(i[near], j[near], dx[near], dy[near], dvx[near]):
        gx, gy, s = separation(x[a], y[a], x[b], y[b], 1.0, offset)
        assert (gx, gy) == pytest.approx((ex, ey), abs=1e-12)
        assert -s * 1.0 == pytest.approx(edv, abs=1e-12)  # image velocity, v = 0 otherwise


def test_crossing_the_top_reenters_shifted():
    """Leaving through the top: y - L, x - offset (mod L), v_x - shear_rate L; and back."""
    L, offset, image_vx = 1.0, 0.3, 2.0
    x, y, vx = np.array([0.1, 0.5]), np.array([1.02, -0.01]), np.array([0.7, -0.2])
    wrap(x, y, None, vx, L, offset, image_vx)
    assert x == pytest.approx([0.8, 0.8])
    assert y == pytest.approx([0.02, 0.99])
    assert vx == pytest.approx([-1.3, 1.8])


@pytest.mark.parametrize("strain", [0.0, 0.137, 0.5, 0.93, 2.71])
def test_forces_vanish_on_affinely_sheared_lattice(strain):
    """A square lattice carried by v = (shear_rate (y - L/2), 0) to any strain is,
    with its Lees-Edwards images, an infinite sheared Bravais lattice: every
    pressure and friction force cancels by inversion symmetry, at every image
    offset. Tolerance: round-off of ~40 pair forces of size m c_s^2 / h."""
    p = sph.Params(n_side=16, mach=0.1, eta0=0.5)
    engine = affine_lattice(p, strain)
    ax, ay = engine.accelerations()
    scale = p.c_s**2 / p.h
    assert np.abs(ax).max() < 1e-11 * scale
    assert np.abs(ay).max() < 1e-11 * scale
    d = engine.d
    assert d.std() < 1e-13 * d.mean()


def test_lattice_at_rest_has_no_conservative_shear_stress():
    """On a perfect square lattice at rest the density is uniform and the sums of
    F^cons in Eq. (7) vanish identically (paper, Sec. IV): P_xy_pot is round-off
    against the background pressure."""
    p = sph.Params(mach=0.1)
    engine = affine_lattice(p, 0.0)
    engine.vx[:] = 0.0
    engine.model = engine.model._replace(shear_rate=0.0)
    values = observables(engine.measure(), p.mass, p.volume, p.n_particles)
    assert engine.d.std() < 1e-13 * engine.d.mean()
    assert abs(values["P_xy_pot"]) < 1e-12 * values["pressure"]
    assert values["P_xy_diss"] == 0.0 and values["P_xy_kin"] == 0.0
