import numpy as np
import pytest

import sph
from sph.engine.integrate import Integrator
from sph.run.engine_setup import engine_setup
from sph.run.lattice import lattice_sites


@pytest.fixture(scope="session")
def relaxed_ma01():
    """A relaxed, disordered N = 32^2 state at Ma 0.1 (the paper's model)."""
    return sph.relax(sph.Params(mach=0.1), progress=False)


@pytest.fixture(scope="session")
def relaxed_small_ma3():
    """A relaxed N = 16^2 state at Ma 3, for quick dynamics tests."""
    return sph.relax(sph.Params(n_side=16, mach=3.0), progress=False)


def affine_lattice(params, strain):
    """Square lattice advected by the shear profile to ``strain``, with that profile.

    Returns an Integrator at time = strain / shear_rate, so that its image offset
    is strain * L mod L: the infinite system is then an affinely sheared
    Bravais lattice, on which every SPH force vanishes by inversion symmetry.
    """
    x, y = lattice_sites(params)
    u = params.shear_rate * (y - 0.5 * params.box_length)
    x = (x + u * strain / params.shear_rate) % params.box_length
    return Integrator(engine_setup(params), x, y, u, np.zeros_like(y),
                      time=strain / params.shear_rate)


def random_configuration(params, seed):
    """Uniformly random positions and velocities (a stress test for the geometry)."""
    rng = np.random.default_rng(seed)
    n = params.n_particles
    x, y = rng.uniform(0, params.box_length, (2, n))
    vx, vy = rng.normal(0, 0.3, (2, n))
    return x, y, vx, vy
