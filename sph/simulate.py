"""Run drivers: the relaxation prerun and the sheared production run.

Both return xarray Datasets that follow the project's data contract (see the
README): a *state* (positions and velocities to start from) and a *series*
(the stress parts and other observables in time, acceleration samples,
optional field snapshots). The Python layer holds validation, recording and
progress; all stepping happens in :class:`sph.integrate.Integrator`.
"""

import math
import time

import numpy as np
import xarray as xr

from .box import streaming_velocity
from .integrate import Integrator
from .lattice import lattice_order, perturbed_lattice
from .params import ParameterError, Params
from .progress import Progress
from .provenance import now, provenance_attrs
from .stress import observables
from .timestep import choose_time_step, force_limit

SERIES_UNITS = {
    "P_xy_kin": ("kinetic part of P_xy, m sum c_x c_y / V", "mass time-2"),
    "P_xy_pot": ("potential (conservative) part of P_xy, sum F_x^cons y_ij / V", "mass time-2"),
    "P_xy_diss": ("dissipative part of P_xy, sum F_x^diss y_ij / V (Eq. A5 ordering)",
                  "mass time-2"),
    "P_xy_diss_transposed": ("dissipative virial in the other ordering, sum x_ij F_y^diss / V",
                             "mass time-2"),
    "pressure": ("mean normal stress (P_xx + P_yy)/2, all parts", "mass time-2"),
    "rho_mean": ("mean SPH density m <d_i>", "mass length-2"),
    "kinetic_energy": ("peculiar kinetic energy sum m c^2 / 2", "mass length2 time-2"),
    "dissipation": ("dissipation rate D = -sum v_ij . F_ij^diss", "mass length2 time-3"),
}


class RelaxationError(RuntimeError):
    """The prerun did not reach a disordered, calm state within its step cap."""


class SimulationError(RuntimeError):
    """A run produced non-finite values."""


def _positive_int(name, value, minimum=1):
    if not isinstance(value, int | np.integer) or isinstance(value, bool) or value < minimum:
        raise ParameterError(f"{name} = {value!r} is not allowed: an integer >= {minimum} is required")
    return int(value)


def relax(params: Params, *, eta0: float = 0.1, displacement: float = 3.0,
          order_tol: float = 10.0, calm_tol: float = 1e-3, cycle_sound_times: float = 10.0,
          max_steps: int = 200_000, progress: bool = True) -> xr.Dataset:
    """Relax a perturbed square lattice, without shear, into a disordered calm state.

    Every lattice site is moved uniformly within +-displacement/2 spacings;
    then cycles of ``cycle_sound_times`` sound crossings of one spacing are run
    at viscosity ``eta0``, each starting with the velocities set to zero. After
    each cycle the lattice order S (:func:`sph.lattice.lattice_order`) and the
    velocity level v_rms are measured; the run stops when S < order_tol / N
    (disordered: S is about 1/N without lattice memory) and v_rms < calm_tol c_s
    (calm: the configuration no longer releases energy). Measured on the default
    model: a displacement of one spacing relaxes part of the way back to the
    lattice (S N grows to about 50), three spacings stay disordered (S N < 2).
    Raises :class:`RelaxationError` if ``max_steps`` pass first.
    """
    if not (math.isfinite(eta0) and eta0 > 0):
        raise ParameterError(f"relaxation eta0 = {eta0!r} is not allowed: eta0 must be > 0")
    if not (math.isfinite(displacement) and displacement > 0):
        raise ParameterError(f"displacement = {displacement!r} is not allowed: > 0 spacings")
    for name, value in (("order_tol", order_tol), ("calm_tol", calm_tol),
                        ("cycle_sound_times", cycle_sound_times)):
        if not (math.isfinite(value) and value > 0):
            raise ParameterError(f"{name} = {value!r} is not allowed: must be > 0")
    max_steps = _positive_int("max_steps", max_steps)
    started, wall = now(), time.perf_counter()
    step = choose_time_step(params, eta0=eta0)
    cycle = max(10, math.ceil(cycle_sound_times * params.spacing / (params.c_s * step.dt)))
    rng = np.random.default_rng(params.seed)
    x, y = perturbed_lattice(params, displacement, rng)
    zero = np.zeros_like(x)
    engine = Integrator(params, x, y, zero, zero, eta0=eta0, shear_rate=0.0)
    n = params.n_particles
    history = {"lattice_order": [], "v_rms": []}
    report = Progress(max_steps, "relax", enabled=progress)
    while True:
        if engine.steps + cycle > max_steps:
            raise RelaxationError(
                f"relaxation not reached in max_steps = {max_steps}: lattice order S N = "
                f"{history['lattice_order'][-1] * n if history['lattice_order'] else float('nan'):.3g}"
                f" (need < {order_tol:g}), v_rms / c_s = "
                f"{history['v_rms'][-1] / params.c_s if history['v_rms'] else float('nan'):.3g}"
                f" (need < {calm_tol:g}); raise max_steps or eta0")
        engine.vx[:] = 0.0
        engine.vy[:] = 0.0
        engine.advance(cycle, step.dt)
        order = lattice_order(engine.x, engine.y, params)
        v_rms = float(np.sqrt(np.mean(engine.vx**2 + engine.vy**2)))
        if not (math.isfinite(v_rms) and np.all(np.isfinite(engine.x))):
            raise SimulationError(f"relaxation blew up by step {engine.steps} (dt = {step.dt:.3g})")
        history["lattice_order"].append(order)
        history["v_rms"].append(v_rms)
        report.update(engine.steps, f"S N = {order * n:.2f}, v_rms/c_s = {v_rms / params.c_s:.2e}")
        if order * n < order_tol and v_rms < calm_tol * params.c_s:
            break
    report.finish(engine.steps)
    settings = {"relax_eta0": eta0, "relax_displacement": displacement,
                "relax_order_tol": order_tol, "relax_calm_tol": calm_tol,
                "relax_cycle_steps": cycle, "relax_max_steps": max_steps,
                "relax_steps": engine.steps, "relax_dt": step.dt, "relax_dt_source": step.source,
                "relax_lattice_order_final": history["lattice_order"][-1],
                "relax_v_rms_final": history["v_rms"][-1]}
    model = {k: v for k, v in params.as_attrs().items() if k not in ("eta0", "dt")}
    particle = np.arange(n)
    ds = xr.Dataset(
        {name: ("particle", engine.by_id(values), {"units": units})
         for name, values, units in (("x", engine.x, "length"), ("y", engine.y, "length"),
                                     ("vx", engine.vx, "length time-1"),
                                     ("vy", engine.vy, "length time-1"))},
        coords={"particle": particle, "cycle": np.arange(len(history["v_rms"]))})
    ds["relax_lattice_order"] = ("cycle", np.array(history["lattice_order"]),
                                 {"long_name": "lattice structure factor S after each cycle"})
    ds["relax_v_rms"] = ("cycle", np.array(history["v_rms"]),
                         {"long_name": "rms velocity after each cycle", "units": "length time-1"})
    ds.attrs = {"sph_kind": "state", **model, **settings,
                **provenance_attrs({**model, **settings}, started=started,
                                   wall_seconds=time.perf_counter() - wall,
                                   what="Relaxed SPH state (no shear)")}
    return ds


def state_params(state: xr.Dataset, **changes) -> Params:
    """The model parameters a state was relaxed with, with ``changes`` applied."""
    return Params.from_attrs(state.attrs).replace(**changes)


def shear(state: xr.Dataset, params: Params | None = None, *, steps: int,
          sample_every: int = 100, accel_every: int = 1000, snapshot_every: int = 0,
          dt_factor: float = 1.0, progress: bool = True, inputs=()) -> xr.Dataset:
    """Shear a relaxed ``state`` under Lees-Edwards boundaries and record the stress.

    ``params`` defaults to the state's own (:func:`state_params`); its model
    part (n_side, kappa, mach, gamma, rho0, box_length) must match the state.
    The imposed profile u_x = shear_rate (y - L/2) is added to the state's
    velocities (after removing their mean). Every ``sample_every`` steps the
    means over those steps of P_xy_kin, P_xy_pot, P_xy_diss and the other
    SERIES_UNITS observables are recorded; every ``accel_every`` steps (0: never)
    a_x of all particles; every ``snapshot_every`` steps (0: never) the fields.
    ``inputs`` are paths whose sha256 goes into the provenance (the state file).
    """
    steps = _positive_int("steps", steps)
    sample_every = _positive_int("sample_every", sample_every)
    accel_every = _positive_int("accel_every", accel_every, minimum=0)
    snapshot_every = _positive_int("snapshot_every", snapshot_every, minimum=0)
    for name, every in (("steps", steps), ("accel_every", accel_every),
                        ("snapshot_every", snapshot_every)):
        if every % sample_every:
            raise ParameterError(f"{name} = {every} is not allowed: it must be a multiple of "
                                 f"sample_every = {sample_every}")
    own = state_params(state)
    params = own if params is None else params
    for name in ("n_side", "kappa", "mach", "gamma", "rho0", "box_length"):
        if not math.isclose(getattr(params, name), getattr(own, name)):
            raise ParameterError(f"{name} = {getattr(params, name)!r} does not match the state's "
                                 f"{getattr(own, name)!r}: relax a state with these parameters")
    started, wall = now(), time.perf_counter()
    step = choose_time_step(params, factor=dt_factor)
    x = state["x"].values
    y = state["y"].values
    vx = state["vx"].values - state["vx"].values.mean()
    vy = state["vy"].values - state["vy"].values.mean()
    vx = vx + streaming_velocity(y, params.shear_rate, params.box_length)
    engine = Integrator(params, x, y, vx, vy, eta0=params.eta0, shear_rate=params.shear_rate)
    n_records = steps // sample_every
    records = {name: np.empty(n_records) for name in SERIES_UNITS}
    accel, accel_time, snaps, snap_time = [], [], [], []
    dt_force_min = math.inf
    report = Progress(steps, f"shear eta0={params.eta0:g} Ma={params.mach:g}", enabled=progress)
    for k in range(n_records):
        values = observables(engine.advance(sample_every, step.dt), params.mass,
                             params.volume, params.n_particles)
        if not all(math.isfinite(v) for v in values.values()):
            raise SimulationError(f"non-finite observables by step {engine.steps} (t = "
                                  f"{engine.time:.6g}, dt = {step.dt:.3g}, {step.source})")
        for name in SERIES_UNITS:
            records[name][k] = values[name]
        ax, ay = engine.accelerations()
        dt_force_min = min(dt_force_min, force_limit(params.h, float(np.sqrt(ax**2 + ay**2).max())))
        if accel_every and engine.steps % accel_every == 0:
            accel.append(engine.by_id(ax).astype(np.float32))
            accel_time.append(np.full(params.n_particles, engine.time))
        if snapshot_every and engine.steps % snapshot_every == 0:
            cx, cy = engine.peculiar_velocities()
            snaps.append([engine.by_id(v) for v in (engine.x, engine.y, cx, cy, ax, ay,
                                                    params.mass * engine.d)])
            snap_time.append(engine.time)
        report.update(engine.steps, f"eta_total/eta0 = "
                      f"{-sum(values[p] for p in ('P_xy_kin', 'P_xy_pot', 'P_xy_diss')) / (params.shear_rate * params.eta0):.3g}")
    times = (np.arange(n_records) + 1) * sample_every * step.dt
    ds = xr.Dataset(coords={"time": ("time", times, {
        "units": "time", "long_name": "end of the averaging window of sample_every steps"})})
    for name, (long_name, units) in SERIES_UNITS.items():
        ds[name] = ("time", records[name], {"long_name": long_name, "units": units,
                                            "cell_methods": "time: mean"})
    ds["step"] = ("time", (np.arange(n_records) + 1) * sample_every)
    ds["accel_x"] = ("sample", np.concatenate(accel) if accel else np.empty(0, np.float32), {
        "long_name": "x acceleration of every particle, every accel_every steps",
        "units": "length time-2", "normalised": 0})
    ds["sample_time"] = ("sample", np.concatenate(accel_time) if accel else np.empty(0))
    if snaps:
        names = ("x", "y", "cx", "cy", "ax", "ay", "rho")
        fields = np.array(snaps)  # snapshot, field, particle
        for f, name in enumerate(names):
            ds[f"snapshot_{name}"] = (("snapshot", "particle"), fields[:, f, :])
        ds = ds.assign_coords(snapshot_time=("snapshot", np.array(snap_time)))
    run = {"steps": steps, "sample_every": sample_every, "accel_every": accel_every,
           "snapshot_every": snapshot_every, "dt_factor": dt_factor}
    config = {**params.as_attrs(), **step.as_attrs(), **run}
    ds.attrs = {"sph_kind": "series", **config,
                "dt_limit_force_min": dt_force_min, "neighbour_rebuilds": engine.rebuilds,
                "state_config_sha256": state.attrs.get("config_sha256", "unknown"),
                "state_git_commit": state.attrs.get("git_commit", "unknown"),
                **provenance_attrs(config, inputs=inputs, started=started,
                                   wall_seconds=time.perf_counter() - wall,
                                   what="SPH shear stress time series (Lees-Edwards)")}
    return ds
