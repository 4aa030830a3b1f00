"""Initial square lattice, its perturbation, and a measure of lattice order."""

import numpy as np

from .params import Params


def square_lattice(params: Params) -> tuple[np.ndarray, np.ndarray]:
    """Positions (x, y) of the n_side x n_side lattice with cell-centred sites."""
    sites = (np.arange(params.n_side) + 0.5) * params.spacing
    x, y = np.meshgrid(sites, sites)
    return x.ravel(), y.ravel()


def perturbed_lattice(params: Params, displacement: float, rng: np.random.Generator):
    """Lattice with every site moved uniformly within +-displacement/2 spacings in x and y.

    A displacement of one spacing removes the lattice's Bragg peak at once
    (the mean of exp(i k u) over u uniform in one spacing vanishes at the
    lattice wave vector); the relaxation then decides whether it stays away.
    """
    x, y = square_lattice(params)
    shift = displacement * params.spacing
    x = (x + rng.uniform(-0.5, 0.5, x.size) * shift) % params.box_length
    y = (y + rng.uniform(-0.5, 0.5, y.size) * shift) % params.box_length
    return x, y


def lattice_order(x: np.ndarray, y: np.ndarray, params: Params) -> float:
    """Structure factor at the initial lattice's wave vectors, in [0, 1].

    S = max over k in {(2 pi n_side / L) e_x, (2 pi n_side / L) e_y} of
    |(1/N) sum_i exp(i k . r_i)|^2: 1 on the lattice, about 1/N when the
    positions are uncorrelated with it.
    """
    k = 2.0 * np.pi * params.n_side / params.box_length
    return float(max(np.abs(np.mean(np.exp(1j * k * x))) ** 2,
                     np.abs(np.mean(np.exp(1j * k * y))) ** 2))
