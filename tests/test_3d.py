"""The engine in three dimensions: the same loops as in 2D with the z arrays present
(:mod:`sph.engine.zaxis`), against the O(N^2) all-images reference (tests/reference.py)
and the continuum values of each viscous force.

The box is the unit cube, the flow along x, the gradient along y, z plainly periodic;
kappa = h/dx = 2 gives about 33 neighbours inside h (the 2D paper's 28 at kappa = 3).
"""

import math
import numpy as np
import pytest

import sph
from sph.analysis.statistics import radial_distribution
from sph.cli import main
from sph.engine.box import streaming_velocity
from sph.engine.forces import VISCOUS_FORCES
from sph.engine.integrate import Integrator
from sph.engine.kernel import KERNELS, kernel_w0
from sph.engine.stress import OBSERVABLES, observables
from sph.run.engine_setup import engine_setup

from . import reference

def _scheme(kernel: str, viscous_force: str):
    """The paper's scheme in the fast tier, the others marked slow (seconds each)."""
    slow = (kernel, viscous_force) != ("lucy", "espanol-revenga")
    return pytest.param(kernel, viscous_force, marks=pytest.mark.slow if slow else ())


#: every kernel with Eq. (5), and Lucy's with every other viscous force
SCHEMES = [_scheme(k, v) for k, v in ([(k, "espanol-revenga") for k in KERNELS]
                                      + [("lucy", v) for v in list(VISCOUS_FORCES)[1:]])]


def model(**changes) -> sph.Params:
    """A 3D model in the unit box: Params with dimension 3 and ``changes``."""
    return sph.Params(dimension=3, **changes)


def cubic_lattice(m: sph.Params):
    """Sites of the n_side^3 cubic lattice, cell-centred."""
    sites = (np.arange(m.n_side) + 0.5) * m.box_length / m.n_side
    x, y, z = np.meshgrid(sites, sites, sites, indexing="ij")
    return x.ravel(), y.ravel(), z.ravel()


def random_state(m: sph.Params, seed: int, speed=0.3):
    """Uniformly random positions and random velocities about the shear profile, with no
    net peculiar momentum (with a net y momentum P_y the peculiar x momentum would drift
    by shear_rate P_y t)."""
    rng = np.random.default_rng(seed)
    x, y, z = rng.uniform(0, m.box_length, (3, m.n_particles))
    vx, vy, vz = (v - v.mean() for v in rng.normal(0, speed, (3, m.n_particles)))
    return x, y, z, vx + streaming_velocity(y, m.shear_rate, m.box_length), vy, vz


def perturbed_lattice_engine(m: sph.Params, seed=3, speed=0.05):
    """The lattice moved by up to a third of a spacing, with the shear profile and a small
    random velocity: a sheared run's start."""
    rng = np.random.default_rng(seed)
    spacing = m.box_length / m.n_side
    x, y, z = (c + rng.uniform(-1 / 6, 1 / 6, c.size) * spacing for c in cubic_lattice(m))
    vx, vy, vz = rng.normal(0, speed, (3, m.n_particles))
    vx = vx + streaming_velocity(y, m.shear_rate, m.box_length)
    return Integrator(engine_setup(m), x, y, vx, vy, z=z, vz=vz)


@pytest.mark.parametrize("kernel", KERNELS)
def test_kernels_are_normalised_in_3d(kernel):
    """4 pi int_0^h r^2 w dr = 1 by the trapezoidal rule on 200,000 intervals (its error,
    O(1e-10) at the kinks of the splines, is far under the 1e-8 asked), and the engine's
    kernel is the textbook one of the reference (rtol 1e-13)."""
    h = 0.7
    w0 = kernel_w0(kernel, h, 3)
    r = np.linspace(0.0, h, 200_001)
    w = np.array([KERNELS[kernel].w(min(v / h, 1.0), w0) for v in r])
    assert 4 * math.pi * np.trapezoid(r * r * w, r) == pytest.approx(1.0, abs=1e-8)
    np.testing.assert_allclose(w, reference.KERNELS[kernel](r, h, 3)[0], rtol=1e-13,
                               atol=1e-13 * w0)


def assert_matches_reference(engine, m: sph.Params, shear_rate):
    """Densities, forces, virials and dissipation of the engine against the reference at
    its configuration: 1e-12 relative (round-off of sums in another order)."""
    ref = reference.forces(m, engine.x, engine.y, engine.vx, engine.vy, m.eta0, shear_rate,
                           engine.offset, z=engine.z, vz=engine.vz)
    np.testing.assert_allclose(engine.d, ref["d"], rtol=1e-12)
    scale = max(np.abs(ref[f]).max() for f in ("fx", "fy", "fz"))
    for name in ("fx", "fy", "fz"):
        np.testing.assert_allclose(getattr(engine, name), ref[name], atol=1e-12 * scale,
                                   err_msg=name)
    obs = dict(zip(OBSERVABLES, engine.measure()))
    virial_scale = np.abs(ref["W_cons"]).max() + np.abs(ref["W_diss"]).max()
    conservative = {"Wc_xx": (0, 0), "Wc_xy": (0, 1), "Wc_yy": (1, 1), "Wc_zz": (2, 2)}
    for slot, (a, b) in conservative.items():
        assert obs[slot] == pytest.approx(ref["W_cons"][a, b], abs=1e-12 * virial_scale), slot
    for slot, (a, b) in {"Wd_xx": (0, 0), "Wd_xy": (0, 1), "Wd_yx": (1, 0), "Wd_yy": (1, 1),
                         "Wd_zz": (2, 2)}.items():
        assert obs[slot] == pytest.approx(ref["W_diss"][a, b], abs=1e-12 * virial_scale), slot
    assert obs["D"] == pytest.approx(ref["dissipation"], rel=1e-10, abs=1e-14)


@pytest.mark.parametrize("kernel, viscous_force", SCHEMES)
def test_forces_match_the_all_images_reference(kernel, viscous_force):
    """A random sheared configuration (N = 10^3, kappa = 2, offset 0.37 L): every density,
    force component, virial (zz included, for the pressure) and the dissipation rate as
    the O(N^2) reference that tries all 27 images; the pair forces sum to zero (momentum,
    1e-12 of sum |F|)."""
    m = model(n_side=10, kappa=2.0, mach=0.1, eta0=0.1, kernel=kernel,
                viscous_force=viscous_force)
    x, y, z, vx, vy, vz = random_state(m, seed=7)
    engine = Integrator(engine_setup(m), x, y, vx, vy, time=0.37, z=z, vz=vz)
    assert_matches_reference(engine, m, m.shear_rate)
    for name in ("fx", "fy", "fz"):
        f = getattr(engine, name)
        assert abs(f.sum()) < 1e-12 * np.abs(f).sum()


@pytest.mark.parametrize("n_side, direct", [(10, True), (6, False)])
def test_forces_of_the_other_pair_lists(n_side, direct):
    """The pairs inside h built with their geometry (the kinetic regime's list) and, in a
    box of under 6 cells a side, the list of every pair tested: the same forces as the
    reference (Lucy, Eq. 5 in 3D, N = 10^3 and 6^3, kappa = 2)."""
    m = model(n_side=n_side, kappa=2.0, mach=3.0, eta0=0.01)
    x, y, z, vx, vy, vz = random_state(m, seed=11)
    engine = Integrator(engine_setup(m), x, y, vx, vy, time=0.81, z=z, vz=vz)
    engine.direct = direct
    engine._rebuild()
    engine.measure()
    assert engine.lists_direct == direct
    assert_matches_reference(engine, m, m.shear_rate)


def test_momentum_conserved_in_a_sheared_run():
    """Kinetic regime (Ma 3, eta0 = 1e-3, fast random velocities, many Lees-Edwards
    crossings): the peculiar momentum in x, y and z stays at its start to round-off
    (1e-12 of N m shear_rate L) over 600 steps, with the lists rebuilt many times."""
    m = model(n_side=10, kappa=2.0, mach=3.0, eta0=1e-3)
    x, y, z, vx, vy, vz = random_state(m, seed=2, speed=0.5)
    engine = Integrator(engine_setup(m), x, y, vx, vy, z=z, vz=vz)
    scale = m.n_particles * m.mass * m.shear_rate * m.box_length

    def momentum():
        cx = engine.vx - streaming_velocity(engine.y, m.shear_rate, m.box_length)
        return np.array([m.mass * cx.sum(), m.mass * engine.vy.sum(), m.mass * engine.vz.sum()])

    before = momentum()
    engine.advance(600, 1e-3)
    assert engine.rebuilds > 20
    assert np.all(np.abs(momentum() - before) < 1e-12 * scale)


@pytest.mark.parametrize("kernel, viscous_force", SCHEMES)
def test_eta_diss_of_the_affine_shear_tends_to_the_continuum(kernel, viscous_force):
    """The affine shear v = shear_rate (y - L/2) e_x of the cubic lattice: eta_diss /
    eta0 in the (A5) ordering against the continuum value of the force in 3D,
    (a + b/5) / (2c) (:meth:`sph.engine.forces.ViscousForce.continuum`: eta0 for Eq. 5 with
    Espanol & Revenga's 3D coefficients and for Morris's; the artificial viscosity's
    alpha = 20 eta0 / (rho0 c_s h) gives eta0 less its regularisation's share), and the
    other ordering against b/10. The lattice sum replaces the integral: its error must
    shrink from kappa = 2 to kappa = 4 and be under 1% at kappa = 4 (about 270
    neighbours)."""
    expected, expected_other = reference.continuum_eta_diss(viscous_force, kernel, 3)
    chosen = VISCOUS_FORCES[viscous_force]
    if hasattr(chosen, "continuum"):
        assert chosen.continuum(3) == pytest.approx(expected, rel=1e-15)
    error = {}
    for kappa, n_side in ((2.0, 8), (4.0, 12)):
        m = model(n_side=n_side, kappa=kappa, mach=0.1, eta0=0.1, kernel=kernel,
                    viscous_force=viscous_force)
        x, y, z = cubic_lattice(m)
        u = streaming_velocity(y, m.shear_rate, m.box_length)
        engine = Integrator(engine_setup(m), x, y, u, 0 * y, z=z, vz=0 * z)
        values = observables(engine.measure(), m.mass, m.volume, m.n_particles, 3)
        error[kappa] = -values["P_xy_diss"] / (m.shear_rate * m.eta0) / expected - 1
    other = -values["P_xy_diss_transposed"] / (m.shear_rate * m.eta0)
    assert abs(error[4.0]) < 0.01
    assert abs(error[4.0]) < abs(error[2.0])
    assert other == pytest.approx(expected_other, abs=0.01)


def test_a_sheared_run_gives_eta_diss_eta0():
    """Viscous regime (Ma 0.1, eta0 = 0.1, N = 10^3, kappa = 2) from a perturbed lattice:
    over shear times 0.5 to 2, eta_diss = eta0 within 5%, the bias of ~33 neighbours
    (the lattice sum above is off by a few per cent at kappa = 2) and of the density,
    which enters squared; eta_diss of the transposed ordering stays near b/10 = eta0/6,
    far outside that."""
    m = model(n_side=10, kappa=2.0, mach=0.1, eta0=0.1)
    engine = perturbed_lattice_engine(m)
    dt = 0.2 / engine.friction_rate()
    engine.advance(int(0.5 / dt), dt)
    values = observables(engine.advance(int(1.5 / dt), dt), m.mass, m.volume, m.n_particles, 3)
    eta_diss = -values["P_xy_diss"] / (m.shear_rate * m.eta0)
    assert eta_diss == pytest.approx(1.0, abs=0.05)
    assert -values["P_xy_diss_transposed"] / (m.shear_rate * m.eta0) < 0.3


def test_checkpoint_resumes_bit_for_bit():
    """A kinetic-regime run (Ma 3, eta0 = 1e-3) saved after 300 steps and restored goes on
    exactly as the run that never stopped: every array and every observable the same bit
    for bit after 300 more steps."""
    m = model(n_side=10, kappa=2.0, mach=3.0, eta0=1e-3)
    x, y, z, vx, vy, vz = random_state(m, seed=4, speed=0.5)
    straight = Integrator(engine_setup(m), x, y, vx, vy, z=z, vz=vz)
    resumed = Integrator(engine_setup(m), x, y, vx, vy, z=z, vz=vz)
    straight.advance(300, 1e-3)
    resumed.advance(300, 1e-3)
    resumed = Integrator.restore(engine_setup(m), resumed.save())
    expected, got = straight.advance(300, 1e-3), resumed.advance(300, 1e-3)
    np.testing.assert_array_equal(got, expected)
    for name in ("x", "y", "z", "vx", "vy", "vz", "fx", "fy", "fz", "d", "ids"):
        np.testing.assert_array_equal(getattr(resumed, name), getattr(straight, name), name)


def test_the_dimension_and_the_arrays_must_agree():
    """A 3D setup without z, or a 2D one with it, is refused with the arrays named."""
    m = model(n_side=5, kappa=2.0, mach=0.1, eta0=0.1)
    x, y, z, vx, vy, vz = random_state(m, seed=1)
    with pytest.raises(ValueError, match="a 3D run takes x, y, vx, vy, z, vz"):
        Integrator(engine_setup(m), x, y, vx, vy)
    with pytest.raises(ValueError, match="a 2D run takes x, y, vx, vy, not z, vz"):
        Integrator(engine_setup(m)._replace(dimension=2), x, y, vx, vy, z=z, vz=vz)


@pytest.fixture(scope="module")
def state_3d(tmp_path_factory):
    """``sph relax --dim 3`` of N = 8^3 at kappa = 2, Ma 0.1."""
    path = tmp_path_factory.mktemp("relax3d") / "state.nc"
    assert main(["relax", "--dim", "3", "--n-side", "8", "--kappa", "2", "--mach", "0.1",
                 "--out", str(path), "--quiet"]) == 0
    return path


def test_relax_in_3d_writes_a_disordered_calm_state(state_3d):
    """The 3D state holds x, y, z, vx, vy, vz of N = n_side^3 particles inside the box,
    says its dimension, and met the 2D criteria: lattice order S N below order_tol (the
    largest S over the three lattice wave vectors) and v_rms below calm_tol c_s."""
    ds = sph.read_dataset(state_3d, kind="state")
    assert ds.attrs["dimension"] == 3 and ds.attrs["n_particles"] == 512
    for name in ("x", "y", "z", "vx", "vy", "vz"):
        assert ds[name].size == 512
    for name in ("x", "y", "z"):
        assert ds[name].min() >= 0 and ds[name].max() < 1
    assert ds.attrs["relax_lattice_order_final"] * 512 < ds.attrs["relax_order_tol"]
    assert ds.attrs["relax_v_rms_final"] < ds.attrs["relax_calm_tol"] * ds.attrs["c_s"]


def test_shear_in_3d_from_the_cli(state_3d, tmp_path):
    """``sph shear`` on a 3D state: a complete series at Ma 0.1, eta0 = 0.1, its
    dimension and final z, vz recorded; eta_diss within 10% of eta0 over the second
    half of 600 steps (a short run: the 3D check of eta_diss is the longer engine test
    above), and the time step within every limit met."""
    series = tmp_path / "series.nc"
    assert main(["shear", str(state_3d), "--eta0", "0.1", "--steps", "600", "--sample-every",
                 "20", "--accel-every", "100", "--out", str(series), "--quiet"]) == 0
    ds = sph.read_dataset(series, kind="series")
    assert ds.attrs["dimension"] == 3 and ds.attrs["status"] == "complete"
    assert ds["final_z"].size == 512 and ds["final_vz"].size == 512
    assert ds.attrs["dt_within_run_limits"] == 1
    late = ds.P_xy_diss.values[ds.sizes["time"] // 2:]
    assert -late.mean() / (ds.attrs["shear_rate"] * 0.1) == pytest.approx(1.0, abs=0.1)


@pytest.mark.parametrize("argv, words", [
    (["shear", "{state}", "--eta0", "0.1", "--steps", "20", "--sample-every", "10",
      "--snapshot-every", "20", "--out", "{tmp}/x.nc"],
     "snapshot_every = 20 is not allowed in 3D"),
    (["wave", "{state}", "--eta0", "0.1", "--out", "{tmp}/x.nc"],
     "dimension = 3 is not allowed for the shear wave"),
])
def test_what_3d_does_not_run_is_refused(state_3d, tmp_path, capsys, argv, words):
    """Field snapshots (2D maps) and the shear wave are not run in 3D: exit 2, one line
    naming the option, no output."""
    capsys.readouterr()
    assert main([a.format(state=state_3d, tmp=tmp_path) for a in argv]) == 2
    err = capsys.readouterr().err
    assert words in err and "Traceback" not in err and err.count("\n") == 1, err
    assert not (tmp_path / "x.nc").exists()


def test_g_of_r_of_an_ideal_gas_is_one_in_3d():
    """Uniform random points in the unit cube (N = 400, 20 samples): g(r) over [0, 0.3]
    from the 3D shell volumes is 1 in every bin within 5 of its standard errors (a 2D
    normalisation would make it grow as r)."""
    rng = np.random.default_rng(8)
    n, r_max, bins = 400, 0.3, 10
    counts = []
    for _ in range(20):
        p = rng.uniform(0, 1, (n, 3))
        d = p[:, None, :] - p[None, :, :]
        d -= np.round(d)
        r = np.sqrt((d**2).sum(-1))[np.triu_indices(n, 1)]
        counts.append(np.histogram(r[r < r_max], bins=bins, range=(0, r_max))[0])
    g, error = radial_distribution(np.array(counts), r_max, n, 1.0, 3)
    assert np.all(np.abs(g[1:] - 1) < 5 * error[1:])
