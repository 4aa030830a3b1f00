"""Sheared dynamics: conservation, the Verlet list, the stress convention, eta_diss = eta0."""

import numpy as np
import pytest

import sph
from sph.analysis.statistics import block_average, velocity_profile, viscosity
from sph.engine.box import streaming_velocity
from sph.engine.integrate import DIRECT_WINDOWS, Integrator
from sph.engine.forces import VISCOUS_FORCES
from sph.engine.kernel import KERNELS
from sph.engine.stress import observables
from sph.run.engine_setup import engine_setup
from sph.run.timestep import choose_time_step

from . import reference


def sheared_engine(state, eta0, **changes):
    p = sph.state_params(state, eta0=eta0, **changes)
    y = state.y.values
    vx = state.vx.values + streaming_velocity(y, p.shear_rate, p.box_length)
    return p, Integrator(engine_setup(p), state.x.values, y, vx, state.vy.values)


def test_momentum_conserved_in_sheared_run(relaxed_small_ma3):
    """Kinetic regime (Ma 3, eta0 = 1e-4, many Lees-Edwards crossings): the total
    y momentum and the peculiar x momentum stay at their initial values to
    round-off (1e-12 of N m shear_rate L) over 2000 steps."""
    p, engine = sheared_engine(relaxed_small_ma3, 1e-4)
    scale = p.n_particles * p.mass * p.shear_rate * p.box_length

    def momentum():
        cx, cy = engine.peculiar_velocities()
        return p.mass * cx.sum(), p.mass * cy.sum()

    before = momentum()
    engine.advance(2000, 2.3e-3)
    after = momentum()
    assert engine.rebuilds > 5
    assert abs(after[0] - before[0]) < 1e-12 * scale
    assert abs(after[1] - before[1]) < 1e-12 * scale


def test_verlet_list_never_misses_a_pair(relaxed_small_ma3):
    """After every step of an agitated sheared run, every pair closer than h (by
    the all-images reference) is in the Verlet list: the rebuild criterion,
    affine drift of the images included, is safe. The skin is small so that
    the list is reused for several steps and the criterion is exercised."""
    state = relaxed_small_ma3
    p = sph.state_params(state, eta0=3e-4, skin=0.05)
    x, y = state.x.values, state.y.values
    vx = streaming_velocity(y, 1.0, 1.0) + 0.3 * np.sin(7 * y)
    vy = 0.3 * np.cos(5 * x)
    engine = Integrator(engine_setup(p), x, y, vx, vy)
    reused = 0
    for _ in range(150):
        before = engine.rebuilds
        engine.advance(1, 2.3e-3)
        reused += engine.rebuilds == before
        ref = reference.forces(p, engine.x, engine.y, engine.vx, engine.vy, p.eta0, 1.0,
                               engine.offset)
        listed = engine.listed_pairs()
        needed = set(zip(ref["pairs"][0].tolist(), ref["pairs"][1].tolist()))
        assert needed <= listed
    assert reused > 50


def test_stress_convention_gives_eta0(relaxed_ma01):
    """The uniform shear profile imposed on a relaxed disordered configuration:
    the dissipative stress in the (A5) ordering sum F^x y gives eta_diss = eta0;
    the continuum estimate is exactly eta0 for uniform density. Tolerance 3%:
    the SPH density exceeds the number density by ~0.5% (self term; enters
    squared) and the quadrature of the second moment of w' on ~28 neighbours
    is off by 1.5% on the perfect lattice (test below). The other ordering,
    sum x F^y, gives eta0/6 in the continuum: far outside."""
    p, engine = sheared_engine(relaxed_ma01.assign(vx=relaxed_ma01.vx * 0,
                                                   vy=relaxed_ma01.vy * 0), 0.1)
    values = observables(engine.measure(), p.mass, p.volume, p.n_particles)
    eta_diss = -values["P_xy_diss"] / (p.shear_rate * p.eta0)
    other = -values["P_xy_diss_transposed"] / (p.shear_rate * p.eta0)
    assert eta_diss == pytest.approx(1.0, abs=0.03)
    assert other == pytest.approx(1 / 6, abs=0.03)


@pytest.mark.parametrize("kernel, viscous_force", [(k, "espanol-revenga") for k in KERNELS]
                         + [("lucy", v) for v in list(VISCOUS_FORCES)[1:]])
def test_eta_diss_of_every_model_as_the_support_grows(relaxed_ma01, kernel, viscous_force):
    """A dissipative force eta0 m^2 w'/(rho_i rho_j r) [b (e . v) e + a v] gives
    eta_diss / eta0 = (a + b/4) / 2 for any normalised kernel, in the continuum
    (reference.continuum_eta_diss): Eq. (5) (a = 5/3, b = 4/3) and Morris's (a = 2,
    b = 0) give eta0, and the 3D coefficients in 2D (a = b = 5/3) give 25/24 eta0. The
    other ordering, sum x F^y, gives b/8 (eta0/6 for Eq. 5). Monaghan's artificial
    viscosity (b = 16 on the approaching half of the angles) gives eta0 in both, less
    the regularisation's 4.4% (Lucy). On a disordered configuration (the relaxed state's positions, the imposed profile)
    the estimate is off by the density's bias (enters squared) and the quadrature of
    w' on the neighbours. At kappa = 3 these reach 2% (Lucy) to 14% (the quintic
    spline, whose smoothing length h/3 is one spacing); at kappa = 6 (about 110
    neighbours) they were 0.1-0.3%, so 1% must hold there, and the error must have
    shrunk from kappa = 3. (The a, b here are the reference's, tests/reference.py.)"""
    expected, expected_other = reference.continuum_eta_diss(viscous_force, kernel)
    x, y = relaxed_ma01.x.values, relaxed_ma01.y.values
    error = {}
    for kappa in (3.0, 6.0):
        p = sph.Params(mach=0.1, eta0=0.1, kernel=kernel, viscous_force=viscous_force,
                       kappa=kappa)
        engine = Integrator(engine_setup(p), x, y,
                            streaming_velocity(y, p.shear_rate, p.box_length), 0 * y)
        values = observables(engine.measure(), p.mass, p.volume, p.n_particles)
        eta_diss = -values["P_xy_diss"] / (p.shear_rate * p.eta0)
        error[kappa] = eta_diss / expected - 1
    other = -values["P_xy_diss_transposed"] / (p.shear_rate * p.eta0)
    assert abs(error[6.0]) < 0.01
    assert abs(error[6.0]) < abs(error[3.0])
    assert other == pytest.approx(expected_other, abs=0.01)


def test_continuity_density_tracks_the_summation_to_first_order(relaxed_ma01):
    """The continuity equation is the time derivative of the summation (Eq. 1), so the
    continuity density of a run departs from the summation density of its configuration
    only by the time integration, O(dt) with the rate at the step's end. Ma 0.1, eta0 =
    0.1, 0.1 shear times at dt, dt/2 and dt/4: the largest relative departure is below
    1e-4 at dt (measured 2.3e-5) and halves with dt (ratio 2 within 10%; measured 2.00)."""
    departures = []
    for factor in (1.0, 0.5, 0.25):
        p, engine = sheared_engine(relaxed_ma01, 0.1, density="continuity")
        dt = choose_time_step(p, factor=factor).dt
        engine.advance(int(round(0.1 / (p.shear_rate * dt))), dt)
        summed = Integrator(engine_setup(p.replace(density="summation")), engine.x, engine.y,
                            engine.vx, engine.vy, time=engine.time)
        departures.append(np.abs(engine.d / summed.by_id(summed.d) - 1).max())
    assert departures[0] < 1e-4
    for coarse, fine in zip(departures, departures[1:]):
        assert coarse / fine == pytest.approx(2.0, rel=0.1)


@pytest.mark.parametrize("kernel", KERNELS)
def test_lattice_quadrature_of_eta_diss(kernel):
    """On the affinely sheared lattice, eta_diss/eta0 equals the lattice sum that
    replaces the continuum integral, computed here from the lattice vectors and
    the textbook kernel alone (rtol 1e-12: same terms, other order); it differs
    from 1 by the quadrature error of ~28 neighbours (-3.1% to +0.2% with the five
    kernels), which bounds the 3% of the Lucy test above."""
    from .conftest import affine_lattice
    p = sph.Params(mach=0.1, eta0=0.2, kernel=kernel)
    engine = affine_lattice(p, 0.0)
    values = observables(engine.measure(), p.mass, p.volume, p.n_particles)
    dx = p.spacing
    k = np.arange(-4, 5)
    X, Y = np.meshgrid(k * dx, k * dx)
    r = np.hypot(X, Y)
    inside = (r > 0) & (r < p.h)
    w, dw = reference.KERNELS[kernel](r[inside], p.h)
    X, Y, r = X[inside], Y[inside], r[inside]
    rho = p.mass * (reference.KERNELS[kernel](np.zeros(1), p.h)[0][0] + w.sum())
    # per particle: (1/2) sum_j y F^x with v_ij = shear_rate y e_x
    per_particle = 0.5 * np.sum(p.eta0 * p.mass**2 * dw / (3 * rho**2 * r)
                                * (4 * X * X * Y * Y / r**2 + 5 * Y * Y)) * p.shear_rate
    expected = -per_particle * p.n_particles / p.volume / (p.shear_rate * p.eta0)
    got = -values["P_xy_diss"] / (p.shear_rate * p.eta0)
    assert got == pytest.approx(expected, rel=1e-12)
    assert abs(got - 1.0) < 0.04


@pytest.fixture(scope="module")
def viscous_run(relaxed_ma01):
    """Ma 0.1, eta0 = 0.1, 10000 steps (about 9 momentum-diffusion times rho0 L^2 /
    (4 pi^2 eta0)), a snapshot at the end."""
    p = sph.state_params(relaxed_ma01, eta0=0.1)
    return p, sph.shear(relaxed_ma01, p, steps=10_000, sample_every=50, accel_every=0,
                        snapshot_every=10_000, progress=False)


@pytest.mark.slow
def test_short_sheared_run_eta_diss_and_energy_balance(viscous_run):
    """Ma 0.1, eta0 = 0.1, 10000 steps: eta_diss/eta0 = 1 within the 3% of the
    convention test, and the energy balance <D> = eta_total V shear_rate^2 holds
    within 3 standard errors plus 1% (kinetic-energy drift over a finite window
    and the O(dt) lag of the half-step velocity in D)."""
    p, series = viscous_run
    keep = slice(20, None)
    eta = {k: viscosity(series[f"P_xy_{k}"].values[keep], p.shear_rate) for k in
           ("kin", "pot", "diss")}
    assert eta["diss"].mean / p.eta0 == pytest.approx(1.0, abs=0.03)
    total = -(series.P_xy_kin + series.P_xy_pot + series.P_xy_diss).values[keep] / p.shear_rate
    energy = series.dissipation.values[keep] / (p.shear_rate**2 * p.volume)
    diff = block_average(energy - total)
    assert abs(diff.mean) < 3 * diff.stderr + 0.01 * total.mean()
    # the potential part is near 10% of eta0 at Ma 0.1 (paper, Sec. IV)
    assert 0.03 < eta["pot"].mean / p.eta0 < 0.3


@pytest.mark.slow
@pytest.mark.parametrize("kernel, viscous_force, density, gamma",
                         [(k, "espanol-revenga", "summation", 7.0) for k in KERNELS][1:]
                         + [("lucy", v, "summation", 7.0) for v in list(VISCOUS_FORCES)[1:]]
                         + [("lucy", "espanol-revenga", "continuity", 7.0),
                            ("lucy", "espanol-revenga", "summation", 3.0)])
def test_short_sheared_run_of_another_model(relaxed_ma01, kernel, viscous_force, density, gamma):
    """Ma 0.1, eta0 = 0.1, 6000 steps with each other kernel, viscous force, density and
    EOS exponent (from the paper-model state relabelled; the first 1000 steps let it
    adjust): eta_diss is the
    continuum value of the convergence test above (eta0; 25/24 eta0 for the 3D
    coefficients) less at most 5%: the quadrature error of ~28 neighbours (1.0-3.1% on
    the lattice, a deficit with every kernel but the quadric's +0.2%) and the density's
    bias (up to 1%, squared).
    Measured: 1.3-3.7% below with the kernels, 2.2% with the continuity density and with
    gamma = 3. The artificial viscosity (continuum
    0.956 eta0) may fall up to 15% below: its switch on approaching pairs makes eta_diss
    depend at first order on the anisotropy of the sheared pair distribution and on the
    non-affine relative velocities, which cancel at first order in a force on every pair.
    Measured: 0.916 of it; the affine profile on the run's own configurations gives
    0.96-0.98 of it, against 0.988 on the relaxed one. The energy balance holds as in the run
    above."""
    lowest = 0.85 if viscous_force == "monaghan" else 0.95
    expected = reference.continuum_eta_diss(viscous_force, kernel)[0]
    scheme = {"kernel": kernel, "viscous_force": viscous_force, "density": density,
              "gamma": gamma}
    p = sph.state_params(relaxed_ma01, eta0=0.1, **scheme)
    state = relaxed_ma01.assign_attrs(**scheme)
    series = sph.shear(state, p, steps=6000, sample_every=50, accel_every=0, progress=False)
    assert {name: series.attrs[name] for name in scheme} == scheme
    keep = slice(20, None)
    eta_diss = viscosity(series.P_xy_diss.values[keep], p.shear_rate)
    assert lowest < eta_diss.mean / p.eta0 / expected < 1.0
    total = -(series.P_xy_kin + series.P_xy_pot + series.P_xy_diss).values[keep] / p.shear_rate
    energy = series.dissipation.values[keep] / (p.shear_rate**2 * p.volume)
    diff = block_average(energy - total)
    assert abs(diff.mean) < 3 * diff.stderr + 0.01 * total.mean()


@pytest.mark.slow
def test_viscous_flow_follows_the_imposed_profile(viscous_run):
    """The recorded slab means are those of the particles (checked against the final
    snapshot to round-off), and at eta0 = 0.1, many diffusion times after the start,
    the mean profile is the imposed one: shear ratio 1 within 5 standard errors plus
    1e-3, rms deviation within 3 times the noise level."""
    p, series = viscous_run
    last = series.isel(snapshot=-1)
    slab = np.minimum((last.snapshot_y.values * 16 / p.box_length).astype(int), 15)
    direct = [last.snapshot_cx.values[slab == k].mean() for k in range(16)]
    np.testing.assert_allclose(series.vx_deviation.values[-1], direct, rtol=1e-12, atol=1e-14)
    profile = velocity_profile(series.vx_deviation.values[20:], series.y_slab.values,
                               p.shear_rate, p.box_length)
    assert abs(profile.shear_ratio.mean - 1) < 5 * profile.shear_ratio.stderr + 1e-3
    assert profile.rms < 3 * profile.rms_noise


def test_same_seed_same_output_bit_for_bit():
    """Two relaxations and shear runs with the same seed are identical to the bit;
    another seed is not."""
    p = sph.Params(n_side=12, mach=3.0)
    runs = []
    for seed in (4, 4, 5):
        state = sph.relax(p.replace(seed=seed), progress=False)
        series = sph.shear(state, steps=400, sample_every=20, accel_every=200, progress=False)
        runs.append((state, series))
    (s1, r1), (s2, r2), (s3, _) = runs
    for name in ("x", "y", "vx", "vy"):
        assert np.array_equal(s1[name].values, s2[name].values)
    for name in ("P_xy_kin", "P_xy_pot", "P_xy_diss", "accel_x"):
        assert np.array_equal(r1[name].values, r2[name].values)
    assert not np.array_equal(s1.x.values, s3.x.values)


def test_the_pairs_are_built_at_every_step_only_while_a_list_would_not_last(relaxed_small_ma3,
                                                                            relaxed_ma01):
    """Kinetic regime (Ma 3, eta0 = 1e-5, peculiar velocities of 3 c_s): after a window
    of 64 steps with a rebuild nearly every step, the engine builds the pairs inside h
    at every step from the next step on. A calm flow (Ma 0.1, eta0 = 0.01) put in that
    mode goes back to a Verlet list after DIRECT_WINDOWS windows, which then lasts
    many steps."""
    p, engine = sheared_engine(relaxed_small_ma3, 1e-5)
    rng = np.random.default_rng(3)
    engine.vx[:] += 3.0 * p.c_s * rng.standard_normal(p.n_particles)
    engine.vy[:] += 3.0 * p.c_s * rng.standard_normal(p.n_particles)
    dt = choose_time_step(p).dt
    engine.advance(64, dt)
    assert engine.direct and not engine.lists_direct
    before = engine.rebuilds
    engine.advance(64, dt)
    assert engine.lists_direct and engine.rebuilds - before == 64

    p, calm = sheared_engine(relaxed_ma01, 1e-2)
    calm.direct = True
    dt = choose_time_step(p).dt
    for _ in range(DIRECT_WINDOWS):
        assert calm.direct
        calm.advance(64, dt)
    assert not calm.direct
    before = calm.rebuilds
    calm.advance(640, dt)
    assert not calm.lists_direct and calm.rebuilds - before <= 640 / 8


def test_a_stress_summed_every_kth_step_is_the_mean_over_those_steps(relaxed_ma01):
    """Ma 0.1, eta0 = 0.01, the stress summed at every 10th step: 100 steps in one block
    give, to the bit, the mean of what ten blocks of 10 give (each the stress of its last
    step), and the same trajectory: which steps are summed is fixed by their number in
    the run, not by the blocks."""
    p, whole = sheared_engine(relaxed_ma01, 1e-2)
    _, cut = sheared_engine(relaxed_ma01, 1e-2)
    dt = choose_time_step(p).dt
    mean = whole.advance(100, dt, 10)
    total = np.zeros_like(mean)
    for _ in range(10):
        total += cut.advance(10, dt, 10)
    assert np.array_equal(mean, total / 10)
    assert whole.summed_steps == cut.summed_steps == 10
    for name in ("x", "y", "vx", "vy", "fx"):
        assert np.array_equal(getattr(whole, name), getattr(cut, name)), name
    with pytest.raises(ValueError, match="stress_every = 10 sums no step of steps 101-105"):
        whole.advance(5, dt, 10)


def test_the_sums_leave_the_forces_as_they_are(relaxed_ma01):
    """Ma 0.1, eta0 = 0.01: the forces of a step whose stress is not summed are those of a
    step whose stress is, up to how LLVM contracts the multiply-adds of the pair loop
    (a few ulp), so 200 steps summed at every step or at every 10th end with positions
    within 1e-10 L and forces within 1e-10 of the largest (3e-13 measured: round-off
    grown by 200 steps of a chaotic flow)."""
    p, every = sheared_engine(relaxed_ma01, 1e-2)
    _, tenth = sheared_engine(relaxed_ma01, 1e-2)
    dt = choose_time_step(p).dt
    every.advance(200, dt, 1)
    tenth.advance(200, dt, 10)
    assert every.summed_steps == 200 and tenth.summed_steps == 20
    assert np.array_equal(every.ids, tenth.ids)
    assert np.abs(every.x - tenth.x).max() < 1e-10 * p.box_length
    assert np.abs(every.y - tenth.y).max() < 1e-10 * p.box_length
    for forces in ((every.fx, tenth.fx), (every.fy, tenth.fy)):
        scale = np.abs(forces[0]).max()
        assert np.abs(forces[0] - forces[1]).max() < 1e-10 * scale


def test_a_kinetic_flow_sums_the_stress_at_every_step(relaxed_small_ma3, relaxed_ma01):
    """Kinetic regime (Ma 3, eta0 = 1e-5, peculiar velocities of 3 c_s), where a step's
    pair stresses are nearly independent of the last: once the engine builds the pairs at
    every step, the stress is summed at every step whatever stress_every asks, until a
    Verlet list lasts again."""
    p, engine = sheared_engine(relaxed_small_ma3, 1e-5)
    rng = np.random.default_rng(3)
    engine.vx[:] += 3.0 * p.c_s * rng.standard_normal(p.n_particles)
    engine.vy[:] += 3.0 * p.c_s * rng.standard_normal(p.n_particles)
    dt = choose_time_step(p).dt
    engine.advance(100, dt, 10)
    assert engine.kinetic and engine.summed_steps == 10
    engine.advance(100, dt, 10)
    assert engine.summed_steps == 110

    p, calm = sheared_engine(relaxed_ma01, 1e-2)  # a calm flow put in that mode
    calm.direct = calm.kinetic = True
    dt = choose_time_step(p).dt
    for _ in range(DIRECT_WINDOWS + 1):  # the last window tries a Verlet list, which lasts
        calm.advance(100, dt, 10)
    assert not calm.kinetic and calm.summed_steps == 100 * (DIRECT_WINDOWS + 1)
    calm.advance(100, dt, 10)
    assert calm.summed_steps == 100 * (DIRECT_WINDOWS + 1) + 10


def test_a_run_continued_from_a_series_goes_on_where_it_ended(relaxed_small_ma3):
    """Ma 3, eta0 = 1e-3: 200 steps, then 20 more continued from that series
    (``continue_from``, as the time-step check's run does), against 220 steps in one run.
    The positions agree to 1e-6 L (measured 2e-8: the continued run evaluates its first
    forces at the full-step velocities, an O(dt) change of the friction); with the image
    offset of another time they differ by about 4e-4 L, so the Lees-Edwards images carry
    over. The continued series counts its times from its own start and says how it
    started; a failed series has no end to continue from, and the run starts from the
    state."""
    state = relaxed_small_ma3
    p = sph.state_params(state, eta0=1e-3)
    kw = dict(sample_every=20, accel_every=20, progress=False)
    whole = sph.shear(state, p, steps=220, **kw)
    first = sph.shear(state, p, steps=200, **kw)
    then = sph.shear(state, p, steps=20, continue_from=first, **kw)

    def apart(a, b):
        d = (a["final_x"].values - b["final_x"].values + 0.5) % 1.0 - 0.5  # periodic in x
        return np.abs(d).max(), np.abs(a["final_y"].values - b["final_y"].values).max()

    assert max(apart(then, whole)) < 1e-6
    assert then.attrs["start"] == "continued" and first.attrs["start"] == "relaxed"
    assert then["time"].values[0] == pytest.approx(20 * first.attrs["dt"])
    assert then["sample_time"].values[0] == pytest.approx(20 * first.attrs["dt"])
    shifted = sph.shear(state, p, steps=20, continue_from=first.assign_attrs(
        final_time=first.attrs["final_time"] + 0.3), **kw)
    assert apart(shifted, whole)[0] > 1e-4
    failed = sph.shear(state, p, steps=20, continue_from=first.assign_attrs(status="failed"), **kw)
    assert failed.attrs["start"] == "relaxed"
