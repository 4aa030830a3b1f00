"""Densities, pair forces (Eqs. 1, 4-6) and their virials against a brute-force reference."""

import numpy as np
import pytest

import sph
from sph.engine.integrate import Integrator
from sph.engine.forces import MAX_PRODUCT_EXPONENT, VISCOUS_FORCES, eos_pressure
from sph.engine.kernel import KERNELS
from sph.engine.stress import OBSERVABLES
from sph.run.engine_setup import engine_setup
from sph.run.timestep import choose_time_step

from . import reference
from .conftest import random_configuration


def assert_forces_match(engine, ref):
    """The engine's forces equal the reference's to 1e-9 of the largest (sums of a few
    thousand terms in a different order)."""
    scale = np.abs(ref["fx"]).max()
    np.testing.assert_allclose(engine.fx, ref["fx"], rtol=0, atol=1e-9 * scale)
    np.testing.assert_allclose(engine.fy, ref["fy"], rtol=0, atol=1e-9 * scale)


def assert_virial_matches(obs, ref, force):
    """The virial W^ab of the conservative ("cons") or dissipative ("diss") force equals
    the reference's to 1e-9 relative."""
    if force == "cons":
        got = np.array([[obs["Wc_xx"], obs["Wc_xy"]], [obs["Wc_xy"], obs["Wc_yy"]]])
    else:
        got = np.array([[obs["Wd_xx"], obs["Wd_xy"]], [obs["Wd_yx"], obs["Wd_yy"]]])
    want = ref["W_cons" if force == "cons" else "W_diss"]
    np.testing.assert_allclose(got, want, rtol=1e-9, atol=1e-12 * np.abs(want).max())



def assert_all_match_the_reference(p, engine, raw):
    """Densities (1e-12), forces, virials and dissipation (1e-9) of ``engine``, with the
    raw observables ``raw``, equal the all-images reference's, and so do its pairs
    inside h in number; compared in the engine's order (it wraps and reorders). Returns
    the reference."""
    obs = dict(zip(OBSERVABLES, raw))
    ref = reference.forces(p, engine.x, engine.y, engine.vx, engine.vy, p.eta0, p.shear_rate,
                           engine.offset)
    assert engine.n_interacting == len(ref["pairs"][0])
    np.testing.assert_allclose(engine.d, ref["d"], rtol=1e-12)
    assert_forces_match(engine, ref)
    assert_virial_matches(obs, ref, "cons")
    assert_virial_matches(obs, ref, "diss")
    assert obs["D"] == pytest.approx(ref["dissipation"], rel=1e-9)
    return ref


@pytest.mark.parametrize("kernel", KERNELS)
@pytest.mark.parametrize("n_side", [12, 24])  # brute-force pair search / cell list
@pytest.mark.parametrize("time", [0.0, 0.37, 1.8])
def test_engine_matches_all_images_reference(n_side, time, kernel):
    """Random positions and velocities in a sheared box, with every kernel: the
    engine's densities, forces, virials and dissipation equal the O(N^2) all-images
    reference (textbook kernel forms) to 1e-9 relative (sums of a few thousand terms
    in a different order)."""
    p = sph.Params(n_side=n_side, mach=3.0, eta0=0.3, kernel=kernel)
    x, y, vx, vy = random_configuration(p, seed=n_side)
    engine = Integrator(engine_setup(p), x, y, vx, vy, time=time)
    assert_all_match_the_reference(p, engine, engine.measure())


@pytest.mark.parametrize("n_side", [12, 24])  # brute-force pair search / cell list
@pytest.mark.parametrize("time", [0.0, 0.37, 1.8])
def test_pairs_built_at_every_step_match_the_reference(n_side, time):
    """Where a Verlet list would last one step (the kinetic regime), the engine builds
    the pairs inside h directly, their geometry from the cell images of the build
    instead of the minimum image: on the same random sheared configurations the
    densities, forces, virials and dissipation equal the all-images reference (1e-9,
    as above), after a step of zero length in that mode, and its pairs are exactly the
    reference's pairs inside h."""
    p = sph.Params(n_side=n_side, mach=3.0, eta0=0.3)
    engine = Integrator(engine_setup(p), *random_configuration(p, seed=n_side), time=time)
    engine.direct = True
    obs = engine.advance(1, 0.0)
    assert engine.lists_direct
    ref = assert_all_match_the_reference(p, engine, obs)
    assert engine.listed_pairs() == set(zip(ref["pairs"][0].tolist(), ref["pairs"][1].tolist()))


@pytest.mark.parametrize("viscous_force", list(VISCOUS_FORCES)[1:])
@pytest.mark.parametrize("time", [0.0, 0.37])
def test_every_viscous_force_matches_the_reference(viscous_force, time):
    """The other viscous forces against their textbook forms in the all-images
    reference, on random positions and velocities in a sheared box (1e-9 relative)."""
    p = sph.Params(n_side=24, mach=3.0, eta0=0.3, viscous_force=viscous_force)
    engine = Integrator(engine_setup(p), *random_configuration(p, seed=11), time=time)
    obs = dict(zip(OBSERVABLES, engine.measure()))
    ref = reference.forces(p, engine.x, engine.y, engine.vx, engine.vy, p.eta0, p.shear_rate,
                           engine.offset)
    assert_forces_match(engine, ref)
    assert_virial_matches(obs, ref, "diss")
    assert obs["D"] == pytest.approx(ref["dissipation"], rel=1e-9)


@pytest.mark.parametrize("gamma", [1.0, 3.0, 7.5])
def test_any_eos_exponent_matches_the_reference(gamma):
    """The EOS exponent of Eq. (6) is any gamma >= 1: forces and virials against the
    all-images reference with p = p0 [(rho/rho0)^gamma - 1] (1e-9 relative, as above)."""
    p = sph.Params(n_side=24, mach=3.0, eta0=0.3, gamma=gamma)
    engine = Integrator(engine_setup(p), *random_configuration(p, seed=13), time=0.37)
    obs = dict(zip(OBSERVABLES, engine.measure()))
    ref = reference.forces(p, engine.x, engine.y, engine.vx, engine.vy, p.eta0, p.shear_rate,
                           engine.offset)
    assert_forces_match(engine, ref)
    assert_virial_matches(obs, ref, "cons")


@pytest.mark.parametrize("gamma", [1.0, 2.0, 7.0, 7.5, MAX_PRODUCT_EXPONENT,
                                   MAX_PRODUCT_EXPONENT + 1.0])
def test_eos_by_products_is_pow_to_round_off(gamma):
    """An integral gamma is raised by repeated squaring: each squaring doubles the
    relative error, so p is within gamma ulp of pow's (ulp of the larger of p0
    (rho/rho0)^gamma and p0: the -1 rounds at that scale); a non-integral or larger gamma
    goes to pow (measured: 4 ulp at gamma = 7, 36 at 64, 0 otherwise). Over rho/rho0 in
    [0.5, 1.5]."""
    rho = np.linspace(0.5, 1.5, 1001)
    got = np.array([eos_pressure(r, 2.0, 1.0, gamma) for r in rho])
    power = rho ** gamma
    ulp = np.spacing(2.0 * np.maximum(power, 1.0))
    assert np.all(np.abs(got - 2.0 * (power - 1.0)) <= gamma * ulp)


@pytest.mark.slow  # a compile and a run per scheme
@pytest.mark.parametrize("kernel", ["lucy", "cubic"])
def test_continuity_density_advances_at_the_reference_rate(kernel):
    """One step with the continuity density, random positions and velocities in a sheared
    box: the density grows by dt times the all-images reference rate sum_j (w'/r)
    (r_ij . v_ij) at the step's end positions and half-step velocities (v - dt a / 2),
    to 1e-9 of the largest (measured 1e-13); the forces are the reference's with those
    densities (1e-9, as above)."""
    p = sph.Params(n_side=24, mach=3.0, eta0=0.3, kernel=kernel, density="continuity")
    engine = Integrator(engine_setup(p), *random_configuration(p, seed=3), time=0.37)
    dt = choose_time_step(p).dt
    before = engine.by_id(engine.d)
    engine.advance(1, dt)
    half_vx = engine.vx - 0.5 * dt * engine.fx / p.mass
    half_vy = engine.vy - 0.5 * dt * engine.fy / p.mass
    rate = reference.continuity_rate(p, engine.x, engine.y, half_vx, half_vy, p.shear_rate,
                                     engine.offset)
    got = (engine.d - before[engine.ids]) / dt
    assert np.abs(got - rate).max() < 1e-9 * np.abs(rate).max()
    ref = reference.forces(p, engine.x, engine.y, half_vx, half_vy, p.eta0, p.shear_rate,
                           engine.offset, d=engine.d)
    assert_forces_match(engine, ref)


@pytest.mark.parametrize("kernel, viscous_force", [(k, "espanol-revenga") for k in KERNELS]
                         + [("lucy", v) for v in list(VISCOUS_FORCES)[1:]])
def test_pair_forces_conserve_momentum_exactly(kernel, viscous_force):
    """Each pair force is added to i and subtracted from j: sum F = 0 to round-off."""
    p = sph.Params(n_side=24, mach=0.1, eta0=0.1, kernel=kernel, viscous_force=viscous_force)
    engine = Integrator(engine_setup(p), *random_configuration(p, seed=5), time=0.4)
    scale = np.abs(engine.fx).sum()
    assert abs(engine.fx.sum()) < 1e-12 * scale and abs(engine.fy.sum()) < 1e-12 * scale


@pytest.mark.slow  # a compile and a run per scheme
@pytest.mark.parametrize("kernel, viscous_force", [(k, "espanol-revenga") for k in KERNELS]
                         + [("lucy", v) for v in list(VISCOUS_FORCES)[1:]])
def test_friction_rate_is_the_gershgorin_bound_of_the_friction_matrix(kernel, viscous_force):
    """The friction force of Eq. (5) is linear in the velocities, a_diss = -A v. Built
    column by column from the all-images reference (random sheared configuration,
    N = 12^2), A's 2x2 blocks A_ij (i != j) have spectral norms k_ij whose largest row
    sum max_i sum_j k_ij is the engine's friction_rate (to 1e-9 relative: sums in
    another order), and no eigenvalue of A exceeds twice it (Gershgorin), so
    dt <= 1 / friction_rate keeps an explicit friction step stable. The artificial
    viscosity acts on approaching pairs only; its A is that of every pair approaching,
    the largest it can be: a(-u) - a(u) for a unit velocity u of one particle, since each
    of its pairs approaches under exactly one of u and -u."""
    p = sph.Params(n_side=12, mach=3.0, eta0=0.3, kernel=kernel, viscous_force=viscous_force)
    x, y, vx, vy = random_configuration(p, seed=3)
    engine = Integrator(engine_setup(p), x, y, vx, vy, time=0.37)
    n = p.n_particles
    zero = np.zeros(n)

    def acceleration(vx, vy):
        f = reference.forces(p, engine.x, engine.y, vx, vy, p.eta0, 0.0, engine.offset)
        return np.concatenate([f["fx"], f["fy"]]) / p.mass

    still = acceleration(zero, zero)
    switched = viscous_force not in reference.VISCOUS[2]
    matrix = np.empty((2 * n, 2 * n))
    for k in range(2 * n):
        v = np.zeros(2 * n)
        v[k] = 1.0
        matrix[:, k] = (acceleration(-v[:n], -v[n:]) if switched else still) - acceleration(v[:n], v[n:])
    blocks = matrix.reshape(2, n, 2, n).transpose(1, 3, 0, 2)  # [i, j] -> 2x2 block
    norms = np.linalg.norm(blocks, ord=2, axis=(2, 3))
    np.fill_diagonal(norms, 0.0)
    rate = engine.friction_rate()
    assert rate == pytest.approx(norms.sum(axis=1).max(), rel=1e-9)
    assert np.linalg.eigvalsh(0.5 * (matrix + matrix.T)).max() <= 2 * rate
    np.testing.assert_allclose(matrix, matrix.T, atol=1e-9 * np.abs(matrix).max())


@pytest.mark.slow  # a compile and a run per scheme
@pytest.mark.parametrize("kernel, viscous_force", [(k, "espanol-revenga") for k in KERNELS][1:]
                         + [("quintic", v) for v in list(VISCOUS_FORCES)[1:]])
@pytest.mark.parametrize("kappa", [3.0, 4.5])
def test_the_viscous_limit_follows_the_friction_rate(kernel, viscous_force, kappa):
    """The viscous dt limit was measured with the paper's model (Lucy, Eq. 5); another
    model's is divided by its friction rate relative to the paper's, taken from the
    lattice sums of sph.engine.timestep.lattice_friction and the coefficients of the
    viscous force. That ratio is the ratio of the engine's friction rates on the
    square lattice (to 1e-12: the same sums in another order), so the limit keeps the
    measured margin below the friction bound of every model."""
    from sph.run.timestep import choose_time_step

    from .conftest import affine_lattice
    paper = sph.Params(mach=0.1, eta0=1.0, kappa=kappa)
    other = paper.replace(kernel=kernel, viscous_force=viscous_force)
    engine_ratio = (affine_lattice(other, 0.0).friction_rate()
                    / affine_lattice(paper, 0.0).friction_rate())
    limit_ratio = choose_time_step(paper).limit_viscous / choose_time_step(other).limit_viscous
    assert limit_ratio == pytest.approx(engine_ratio, rel=1e-12)
