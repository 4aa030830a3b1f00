"""Initial square (2D) or cubic (3D) lattice, its perturbation, and a measure of lattice
order. Positions come as a tuple of D coordinate arrays, (x, y) or (x, y, z)."""

import numpy as np

from .params import Params


def lattice_sites(params: Params) -> tuple[np.ndarray, ...]:
    """Positions of the n_side^D lattice with cell-centred sites."""
    sites = (np.arange(params.n_side) + 0.5) * params.spacing
    return tuple(c.ravel() for c in np.meshgrid(*[sites] * params.dimension))


def perturbed_lattice(params: Params, displacement: float, rng: np.random.Generator):
    """Lattice with every site moved uniformly within +-displacement/2 spacings along
    each axis (drawn axis by axis, x first).

    A displacement of one spacing removes the lattice's Bragg peak at once
    (the mean of exp(i k u) over u uniform in one spacing vanishes at the
    lattice wave vector); the relaxation then decides whether it stays away.
    """
    shift = displacement * params.spacing
    return tuple((c + rng.uniform(-0.5, 0.5, c.size) * shift) % params.box_length
                 for c in lattice_sites(params))


def lattice_order(positions, params: Params) -> float:
    """Structure factor at the initial lattice's wave vectors, in [0, 1].

    S = max over k in {(2 pi n_side / L) e_a} of |(1/N) sum_i exp(i k . r_i)|^2 over the
    axes a: 1 on the lattice, about 1/N when the positions are uncorrelated with it.
    """
    k = 2.0 * np.pi * params.n_side / params.box_length
    return float(max(np.abs(np.mean(np.exp(1j * k * c))) ** 2 for c in positions))
