"""Cross-check against LAMMPS (the ``lammps`` extra: the PyPI wheel with MPICH) where the
models coincide: its SPH and DPD-SMOOTH pair styles use the Lucy kernel and the Tait
EOS with gamma = 7,

- ``sdpd/taitwater/isothermal`` (noise off): the 3D Espanol-Revenga coefficients,
  our ``viscous_force="espanol-revenga-3d"``;
- ``sph/taitwater/morris``: our ``viscous_force="morris"``;
- ``sph/taitwater``: Monaghan's artificial viscosity, our ``viscous_force="monaghan"``
  with its alpha.

One configuration (a perturbed lattice with random velocities in a periodic box, our
densities given to LAMMPS in the data file, since LAMMPS integrates the continuity
equation) is written to a LAMMPS data file, and the pair forces are compared atom for
atom, in 2D and in 3D (LAMMPS's SPH styles are native 3D; in 3D the sdpd style's
coefficients are those of our Eq. 5). The densities are compared where LAMMPS sums them, with ``sph/rhosum``, whose
kernel is the quadric (1 - r^2/h^2)^4: our ``kernel="quadric"``. And a shear flow
started from rest, driven by the Lees-Edwards boundary (``fix deform xy erate ... remap
v`` in LAMMPS), is compared by its mean velocity profile. Under CI (CI=true) a missing LAMMPS fails rather than skips.
"""

import ctypes
import os
import sys
from pathlib import Path

import numpy as np
import pytest

import sph
from sph.engine.integrate import Integrator
from sph.run.engine_setup import engine_setup
from sph.run.lattice import lattice_sites
from sph.run.timestep import choose_time_step

pytestmark = pytest.mark.lammps


def _lammps():
    """The lammps module; the wheel's MPICH library is loaded first (the wheel does not
    put it on the loader's path)."""
    mpi = Path(sys.prefix) / "lib" / "libmpi.so.12"
    if mpi.exists():
        ctypes.CDLL(str(mpi), ctypes.RTLD_GLOBAL)
    try:
        import lammps
    except ImportError:
        if os.environ.get("CI") == "true":
            raise
        pytest.skip("LAMMPS is not installed (pip install -e '.[lammps]')")
    return lammps


def write_data(path, engine, params):
    """A LAMMPS data file (atom_style sph: id type rho esph cv x y z) of the engine's
    particles, labelled by their ids, with our densities and velocities (z 0 in 2D); a
    triclinic box of tilt 0 if the run is sheared (for fix deform)."""
    rho = params.mass * engine.d
    tilt = ["0 0 0 xy xz yz"] if params.boundary == "lees-edwards" else []
    z_range = f"0 {params.box_length!r}" if params.dimension == 3 else "-0.5 0.5"
    flat = np.zeros(params.n_particles)
    z, vz = (engine.z, engine.vz) if params.dimension == 3 else (flat, flat)
    lines = ["sph-viscosity configuration", "", f"{params.n_particles} atoms", "1 atom types", "",
             f"0 {params.box_length!r} xlo xhi", f"0 {params.box_length!r} ylo yhi",
             f"{z_range} zlo zhi", *tilt, "", "Masses", "", f"1 {params.mass!r}", "",
             "Atoms # sph", ""]
    lines += [f"{i + 1} 1 {r!r} 0.0 1.0 {x!r} {y!r} {zi!r}" for i, r, x, y, zi in
              zip(engine.ids.tolist(), rho.tolist(), engine.x.tolist(), engine.y.tolist(),
                  z.tolist())]
    lines += ["", "Velocities", ""]
    lines += [f"{i + 1} {vx!r} {vy!r} {vzi!r}" for i, vx, vy, vzi in
              zip(engine.ids.tolist(), engine.vx.tolist(), engine.vy.tolist(), vz.tolist())]
    Path(path).write_text("\n".join(lines) + "\n")


def run_one_step(lammps, data, commands, *names, steps=1, dt=1e-12, dimension=2):
    """The per-atom arrays ``names`` (their ``dimension`` first columns; by atom id) after
    ``commands`` and ``steps`` steps of ``dt`` (one of 1e-12) on the configuration in
    ``data``."""
    lmp = lammps.lammps(cmdargs=["-log", "none", "-screen", "none"])
    try:
        for command in ("units lj", f"dimension {dimension}", "boundary p p p", "atom_style sph",
                        "atom_modify map array", f"read_data {data}", *commands,
                        "neighbor 0.05 bin", "fix integrate all sph", f"timestep {dt!r}",
                        f"run {steps}"):
            lmp.command(command)
        nlocal = lmp.extract_global("nlocal")
        order = np.argsort(lmp.numpy.extract_atom("id")[:nlocal])
        arrays = [lmp.numpy.extract_atom(name)[:nlocal].copy()[order] for name in names]
    finally:
        lmp.close()
    return [a[:, :dimension] if a.ndim == 2 else a for a in arrays]


def perturbed_configuration(params, moving, displacement=0.3):
    """A lattice perturbed by up to ``displacement`` spacings along each axis, with random
    velocities if ``moving``."""
    rng = np.random.default_rng(3)
    shift = displacement * params.spacing
    positions = [(c + rng.uniform(-shift, shift, c.size)) % params.box_length
                 for c in lattice_sites(params)]
    velocities = rng.normal(0, 0.3, (params.dimension, params.n_particles)) * moving
    return Integrator.of(engine_setup(params), positions, list(velocities))


def lammps_forces(lammps, data, params, style, name="f"):
    """Forces (by atom id; or the per-atom array ``name``) after one step of 1e-12: the
    SPH styles take the velocity the integrator extrapolates (vest), which the step sets
    to v. The step moves a particle by |v| 1e-12 L, which changes the forces by about
    1e-10 of their scale."""
    pair = {"sdpd": f"pair_style sdpd/taitwater/isothermal 1e-300 {params.eta0!r} 1",
            "morris": "pair_style sph/taitwater/morris",
            "taitwater": "pair_style sph/taitwater"}[style]
    # the last but one coefficient of the SPH styles: the viscosity, or alpha
    viscosity = params.as_attrs().get("alpha", params.eta0)
    coeff = {"sdpd": f"pair_coeff * * {params.rho0!r} {params.c_s!r} {params.h!r}"}.get(
        style, f"pair_coeff * * {params.rho0!r} {params.c_s!r} {viscosity!r} {params.h!r}")
    return run_one_step(lammps, data, (pair, coeff), name, dimension=params.dimension)[0]


#: the model of each dimension: N = 16^2 at kappa = 3 (about 28 neighbours), N = 8^3 at
#: kappa = 2.5 (about 65)
MODELS = {2: {"n_side": 16, "kappa": 3.0}, 3: {"n_side": 8, "kappa": 2.5, "dimension": 3}}


@pytest.mark.parametrize("dimension", [2, 3])
@pytest.mark.parametrize("moving", [False, True])
@pytest.mark.parametrize("viscous_force, style", [("espanol-revenga-3d", "sdpd"),
                                                  ("morris", "morris"),
                                                  ("monaghan", "taitwater")])
def test_pair_forces_agree_with_lammps(tmp_path, viscous_force, style, moving, dimension):
    """Force for force, on N = 16^2 and 8^3 with our densities, at rest (pressure forces
    only) and with random velocities (then the viscous forces are nearly all of the force):
    agreement within 1e-9 of the largest force. Measured: 1.2e-10 to 2.0e-10 in 2D, 4e-11
    to 1.5e-10 in 3D, from the 1e-12 step (with no step, the pressure forces at rest agreed
    to 1.5e-15 in 2D). Another model is far outside: the paper's Eq. 5 against sdpd
    differs by 7% of the largest force in 2D, the 3D coefficients against Morris's by 22%
    (in 3D Eq. 5 against Morris's: 13%). In 3D this checks the kernel's normalisation,
    Eq. 5's 3D coefficients (espanol-revenga-3d is espanol-revenga there) and the
    artificial viscosity's alpha = 20 eta0 / (rho0 c_s h)."""
    lammps = _lammps()
    p = sph.Params(**MODELS[dimension], mach=3.0, eta0=0.3, viscous_force=viscous_force,
                   boundary="periodic")
    engine = perturbed_configuration(p, moving)
    write_data(tmp_path / "config.data", engine, p)
    theirs = lammps_forces(lammps, tmp_path / "config.data", p, style)
    ours = np.column_stack([engine.by_id(f) for f in (engine.fx, engine.fy, engine.fz)
                            if f is not None])
    assert np.abs(theirs - ours).max() < 1e-9 * np.abs(ours).max()


def test_continuity_rate_agrees_with_lammps_drho(tmp_path):
    """The continuity density's rate, N = 16^2 with random velocities: our one step's
    m (d(t + dt) - d(t)) / dt, whose rate sees the step's end positions and half-step
    velocities, against LAMMPS's drho (sph/taitwater/morris, which integrates the
    continuity equation) on that configuration: within 1e-8 of the largest (the 1e-12
    step moves it by about 1e-10; our difference of densities loses about 1e-13).
    Measured: 8.8e-11. With the summation density, the same step's change differs by
    2.7% (it follows the positions along the step, not the rate at its end)."""
    lammps = _lammps()
    p = sph.Params(n_side=16, mach=3.0, eta0=0.3, viscous_force="morris", density="continuity",
                   boundary="periodic")
    engine = perturbed_configuration(p, moving=True)
    before = engine.d.copy()
    dt = choose_time_step(p).dt
    engine.advance(1, dt)
    assert engine.rebuilds == 0  # the storage order is unchanged
    ours = p.mass * (engine.d - before) / dt
    # the configuration the rate saw, labelled by storage slot
    at_rate = Integrator(engine_setup(p), engine.x, engine.y,
                         engine.vx - 0.5 * dt * engine.fx / p.mass,
                         engine.vy - 0.5 * dt * engine.fy / p.mass)
    write_data(tmp_path / "config.data", at_rate, p)
    theirs = lammps_forces(lammps, tmp_path / "config.data", p, "morris", name="drho")
    assert np.abs(theirs - ours).max() < 1e-8 * np.abs(ours).max()


@pytest.mark.parametrize("dimension", [2, 3])
@pytest.mark.parametrize("kernel", ["quadric", "lucy"])
def test_densities_agree_with_lammps_rhosum(tmp_path, kernel, dimension):
    """Density for density, N = 16^2 and 8^3: LAMMPS's sph/rhosum sums the quadric kernel,
    self term included; ours with kernel="quadric" agrees within 1e-12 (sums of about
    30 or 65 terms in another order; measured 1.1e-15 in 3D), which checks its 3D
    normalisation too. The Lucy kernel's densities differ by up to 1.6% in 2D, 2.7% in
    3D."""
    lammps = _lammps()
    p = sph.Params(**MODELS[dimension], mach=3.0, kernel=kernel, boundary="periodic")
    engine = perturbed_configuration(p, moving=False)
    write_data(tmp_path / "config.data", engine, p)
    theirs = run_one_step(lammps, tmp_path / "config.data",
                          ("pair_style sph/rhosum 1", f"pair_coeff * * {p.h!r}"), "rho",
                          dimension=dimension)[0]
    gap = np.abs(theirs / engine.by_id(p.mass * engine.d) - 1).max()
    if kernel == "quadric":
        assert gap < 1e-12
    else:  # the control: another kernel is far outside
        assert gap > 1e-3


def slab_means(y, vx, box_length, slabs=8):
    """<v_x> in ``slabs`` slabs of y."""
    k = np.minimum((np.mod(y, box_length) / box_length * slabs).astype(int), slabs - 1)
    return np.bincount(k, vx, slabs) / np.bincount(k, minlength=slabs)


@pytest.mark.parametrize("dimension, viscous_force, eta0", [
    (2, "morris", 0.1), (2, "morris", 0.104), (2, "espanol-revenga-3d", 0.1),
    (3, "morris", 0.1), (3, "morris", 0.104)])
def test_shear_flow_from_rest_agrees_with_lammps(tmp_path, dimension, viscous_force, eta0):
    """Lucy with Morris's force, N = 16^2 (8^3 in 3D), Ma 0.1: a fluid at rest sheared by
    the boundary (our Lees-Edwards images; LAMMPS's fix deform xy erate 1 remap v), 2000
    steps of 1e-4, when momentum has diffused over a third of the box: the mean profile
    <v_x>(y) in 8 slabs agrees within 5e-4 of shear_rate L/2. LAMMPS's density follows
    the continuity equation and its integrator is another; measured 1.3e-4, in 2D and in
    3D. The run tests the viscous transport and the boundary: with 4% more viscosity
    (eta0 = 0.104, or in 2D the 3D coefficients' 25/24 eta0) ours differs by 9e-3 (3D:
    1.0e-2)."""
    lammps = _lammps()
    theirs_model = sph.Params(**MODELS[dimension], mach=0.1, eta0=0.1, viscous_force="morris")
    p = theirs_model.replace(viscous_force=viscous_force, eta0=eta0)
    start = perturbed_configuration(theirs_model, moving=False, displacement=0.1)
    write_data(tmp_path / "config.data", start, theirs_model)
    steps, dt = 2000, 1e-4
    commands = ("pair_style sph/taitwater/morris",
                f"pair_coeff * * {p.rho0!r} {p.c_s!r} {theirs_model.eta0!r} {p.h!r}",
                "comm_modify vel yes",
                f"fix shear all deform 1 xy erate {p.shear_rate!r} remap v")
    x, v = run_one_step(lammps, tmp_path / "config.data", commands, "x", "v", steps=steps, dt=dt,
                        dimension=dimension)
    theirs = slab_means(x[:, 1], v[:, 0], p.box_length)
    positions = [start.by_id(c) for c in start.positions]
    ours = Integrator.of(engine_setup(p), positions, [0 * c for c in positions])
    ours.advance(steps, dt)
    gap = np.abs(slab_means(ours.y, ours.vx, p.box_length) - theirs).max()
    scale = p.shear_rate * p.box_length / 2
    assert theirs[-1] > 0.7 * scale and abs(theirs[3]) < 0.05 * scale  # still diffusing
    if (viscous_force, eta0) == ("morris", 0.1):
        assert gap < 5e-4 * scale
    else:  # the controls
        assert gap > 4e-3 * scale
