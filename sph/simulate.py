"""Run drivers: the relaxation prerun and the sheared production run.

Both return xarray Datasets that follow the project's data contract (see the
README): a *state* (positions and velocities to start from) and a *series*
(the stress parts and other observables in time, acceleration samples,
optional field snapshots). The Python layer holds validation, recording,
health checks, checkpoints and progress; all stepping happens in
:class:`sph.integrate.Integrator`.
"""

import hashlib
import json
import math
import time
from dataclasses import dataclass

import numpy as np
import xarray as xr

from .box import streaming_velocity
from .checkpoint import Checkpointer, RunInterrupted, deferred_signals
from .integrate import Integrator
from .lattice import lattice_order, perturbed_lattice
from .params import ParameterError, Params
from .progress import Progress
from .provenance import now, provenance_attrs
from .stress import observables
from .timestep import TimeStep, choose_time_step, flow_limit, force_limit, friction_limit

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
SNAPSHOT_FIELDS = ("x", "y", "cx", "cy", "ax", "ay", "rho")
PROFILE_BINS = 16  # slabs in y of the mean velocity profile (64 particles each at N = 32^2)


class RelaxationError(RuntimeError):
    """The prerun did not reach a disordered, calm state within its step cap."""


class SimulationError(RuntimeError):
    """A run became unphysical; ``partial`` holds what it had recorded, marked failed."""

    def __init__(self, message: str, partial: xr.Dataset | None = None):
        super().__init__(message)
        self.partial = partial


@dataclass(frozen=True)
class HealthLimits:
    """Bounds outside which a run is stopped with a diagnosis.

    density: particle densities allowed, in units of rho0;
    min_separation: closest pair allowed, in lattice spacings; 0 (the default)
    checks nothing. Close approaches are not a sign of trouble in this model:
    the Lucy force vanishes as r -> 0 (w' ~ r), and in the kinetic regime at Ma 3
    pairs pass within 4e-4 spacings of each other in runs that are otherwise sane.
    """

    density: tuple[float, float] = (0.2, 5.0)
    min_separation: float = 0.0


def _positive_int(name, value, minimum=1):
    if not isinstance(value, int | np.integer) or isinstance(value, bool) or value < minimum:
        raise ParameterError(f"{name} = {value!r} is not allowed: an integer >= {minimum} is required")
    return int(value)


def _diagnose(engine: Integrator, step: TimeStep, limits: HealthLimits,
              dt_force_min: float) -> str | None:
    """None if the configuration is sane, else what is wrong, where, and the likely cause."""
    p = engine.params
    where = f"at step {engine.steps} (t = {engine.time:.6g})"
    if dt_force_min < step.dt:
        cause = (f"dt = {step.dt:.3g} is above the force limit {dt_force_min:.3g} "
                 f"reached in this run: use a smaller dt (--dt or --dt-factor)")
    else:
        cause = (f"dt = {step.dt:.3g} ({step.source}) may still be too large for this flow "
                 f"(sound limit {step.limit_sound:.3g}, viscous limit {step.limit_viscous:.3g}); "
                 "try --dt-factor 0.5")
    for name, values in (("x", engine.x), ("y", engine.y), ("v_x", engine.vx),
                         ("v_y", engine.vy), ("density", engine.d)):
        bad = np.flatnonzero(~np.isfinite(values))
        if bad.size:
            return f"{where}: {name} of particle {engine.ids[bad[0]]} is {values[bad[0]]}; {cause}"
    rho = p.mass * engine.d / p.rho0
    for i, bound, word in ((int(np.argmin(rho)), limits.density[0], "below"),
                           (int(np.argmax(rho)), limits.density[1], "above")):
        if (rho[i] < bound) if word == "below" else (rho[i] > bound):
            return (f"{where}: density of particle {engine.ids[i]} is {rho[i]:.3g} rho0, {word} "
                    f"the bound {bound:g} rho0; {cause}")
    closest = engine.closest_pair() if limits.min_separation > 0 else None
    if closest is not None and closest[0] < limits.min_separation * p.spacing:
        r, i, j = closest
        return (f"{where}: particles {engine.ids[i]} and {engine.ids[j]} are {r / p.spacing:.3g} "
                f"spacings apart, closer than {limits.min_separation:g}; {cause}")
    return None


def _identity(config: dict, *arrays: np.ndarray) -> str:
    digest = hashlib.sha256(json.dumps(config, sort_keys=True, default=str).encode())
    for a in arrays:
        digest.update(np.ascontiguousarray(a).tobytes())
    return digest.hexdigest()


def relax(params: Params, *, eta0: float = 0.1, displacement: float = 3.0,
          order_tol: float = 10.0, calm_tol: float = 1e-3, cycle_sound_times: float = 10.0,
          max_steps: int = 200_000, progress: bool = True,
          checkpoint: Checkpointer | None = None) -> xr.Dataset:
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
    model = {k: v for k, v in params.as_attrs().items() if k not in ("eta0", "dt")}
    settings = {"relax_eta0": eta0, "relax_displacement": displacement,
                "relax_order_tol": order_tol, "relax_calm_tol": calm_tol,
                "relax_cycle_steps": cycle, "relax_max_steps": max_steps,
                "relax_dt": step.dt, "relax_dt_source": step.source}
    checkpoint = checkpoint or Checkpointer()
    checkpoint.identity = _identity({**model, **settings})
    saved = checkpoint.load()
    n = params.n_particles
    if saved is None:
        x, y = perturbed_lattice(params, displacement, np.random.default_rng(params.seed))
        zero = np.zeros_like(x)
        engine = Integrator(params, x, y, zero, zero, eta0=eta0, shear_rate=0.0)
        history = {"lattice_order": [], "v_rms": []}
        earlier_wall = 0.0
    else:
        engine = Integrator.restore(params, eta0, 0.0, saved)
        history = {k: list(saved[k]) for k in ("lattice_order", "v_rms")}
        started, earlier_wall = saved["time_start"], saved["wall_seconds"]
    report = Progress(max_steps, "relax", enabled=progress)
    with deferred_signals() as stop:
        while not (history["v_rms"] and history["lattice_order"][-1] * n < order_tol
                   and history["v_rms"][-1] < calm_tol * params.c_s):
            if engine.steps + cycle > max_steps:
                raise RelaxationError(
                    f"relaxation not reached in max_steps = {max_steps}: lattice order S N = "
                    f"{history['lattice_order'][-1] * n if history['v_rms'] else math.nan:.3g}"
                    f" (need < {order_tol:g}), v_rms / c_s = "
                    f"{history['v_rms'][-1] / params.c_s if history['v_rms'] else math.nan:.3g}"
                    f" (need < {calm_tol:g}); raise max_steps or eta0")
            engine.vx[:] = 0.0
            engine.vy[:] = 0.0
            engine.advance(cycle, step.dt)
            problem = _diagnose(engine, step, HealthLimits(), math.inf)
            if problem:
                raise SimulationError(f"relaxation failed {problem}")
            history["lattice_order"].append(lattice_order(engine.x, engine.y, params))
            history["v_rms"].append(float(np.sqrt(np.mean(engine.vx**2 + engine.vy**2))))
            report.update(engine.steps, f"S N = {history['lattice_order'][-1] * n:.2f}, "
                          f"v_rms/c_s = {history['v_rms'][-1] / params.c_s:.2e}")
            if stop.requested or checkpoint.due(engine.steps):
                checkpoint.save({**engine.save(), **{k: np.array(v) for k, v in history.items()},
                                 "time_start": started,
                                 "wall_seconds": earlier_wall + time.perf_counter() - wall},
                                engine.steps)
                if stop.requested:
                    raise RunInterrupted(stop.requested, checkpoint.path)
    report.finish(engine.steps)
    settings.update(relax_steps=engine.steps,
                    relax_lattice_order_final=history["lattice_order"][-1],
                    relax_v_rms_final=history["v_rms"][-1])
    ds = xr.Dataset(
        {name: ("particle", engine.by_id(values), {"units": units})
         for name, values, units in (("x", engine.x, "length"), ("y", engine.y, "length"),
                                     ("vx", engine.vx, "length time-1"),
                                     ("vy", engine.vy, "length time-1"))},
        coords={"particle": np.arange(n), "cycle": np.arange(len(history["v_rms"]))})
    ds["relax_lattice_order"] = ("cycle", np.array(history["lattice_order"]),
                                 {"long_name": "lattice structure factor S after each cycle"})
    ds["relax_v_rms"] = ("cycle", np.array(history["v_rms"]),
                         {"long_name": "rms velocity after each cycle", "units": "length time-1"})
    ds.attrs = {"sph_kind": "state", **model, **settings,
                **provenance_attrs({**model, **settings}, started=started,
                                   wall_seconds=earlier_wall + time.perf_counter() - wall,
                                   what="Relaxed SPH state (no shear)")}
    return ds


def state_params(state: xr.Dataset, **changes) -> Params:
    """The model parameters a state was relaxed with, with ``changes`` applied."""
    return Params.from_attrs(state.attrs).replace(**changes)


class _Recorder:
    """The records of a sheared run: window means, a_x samples, snapshots."""

    def __init__(self, n_records: int, n_particles: int, profile_bins: int,
                 saved: dict | None = None):
        self.series = {name: np.full(n_records, np.nan) for name in SERIES_UNITS}
        self.profile = np.full((n_records, profile_bins), np.nan)
        self.done = 0
        self.n_particles = n_particles
        self.accel, self.accel_time, self.snapshots, self.snapshot_time = [], [], [], []
        self.dt_force_min = math.inf
        self.dt_flow_min = math.inf
        self.dt_friction_min = math.inf
        if saved is not None:
            for name in SERIES_UNITS:
                self.series[name][:] = saved[f"record_{name}"]
            self.profile[:] = saved["record_profile"]
            self.done = int(saved["records_done"])
            self.accel = list(saved["accel"])
            self.accel_time = list(saved["accel_time"])
            self.snapshots = list(saved["snapshots"])
            self.snapshot_time = list(saved["snapshot_time"])
            self.dt_force_min = float(saved["dt_force_min"])
            self.dt_flow_min = float(saved["dt_flow_min"])
            self.dt_friction_min = float(saved.get("dt_friction_min", math.inf))

    def _arrays(self):
        n, f = self.n_particles, len(SNAPSHOT_FIELDS)
        return (np.array(self.accel, np.float32).reshape(-1, n), np.array(self.accel_time),
                np.array(self.snapshots).reshape(-1, f, n), np.array(self.snapshot_time))

    def save(self) -> dict:
        accel, accel_time, snapshots, snapshot_time = self._arrays()
        return {**{f"record_{k}": v for k, v in self.series.items()},
                "record_profile": self.profile, "records_done": self.done,
                "accel": accel, "accel_time": accel_time, "snapshots": snapshots,
                "snapshot_time": snapshot_time, "dt_force_min": self.dt_force_min,
                "dt_flow_min": self.dt_flow_min, "dt_friction_min": self.dt_friction_min}

    def record_profile(self, y: np.ndarray, cx: np.ndarray, box_length: float) -> None:
        """Mean peculiar c_x in each slab of y, now: the deviation of <v_x>(y) from the
        imposed shear_rate (y - L/2)."""
        bins = self.profile.shape[1]
        slab = np.minimum((y * (bins / box_length)).astype(np.int64), bins - 1)
        self.profile[self.done] = (np.bincount(slab, cx, bins)
                                   / np.maximum(np.bincount(slab, minlength=bins), 1))

    def dataset(self, sample_every: int, dt: float, box_length: float) -> xr.Dataset:
        k = self.done
        times = (np.arange(k) + 1) * sample_every * dt
        bins = self.profile.shape[1]
        ds = xr.Dataset(coords={
            "time": ("time", times, {"units": "time",
                                     "long_name": "end of the averaging window of sample_every steps"}),
            "y_slab": ("y_slab", (np.arange(bins) + 0.5) * box_length / bins, {
                "units": "length", "long_name": "centre of the slab in y"})})
        for name, (long_name, units) in SERIES_UNITS.items():
            ds[name] = ("time", self.series[name][:k], {"long_name": long_name, "units": units,
                                                        "cell_methods": "time: mean"})
        ds["step"] = ("time", (np.arange(k) + 1) * sample_every)
        ds["vx_deviation"] = (("time", "y_slab"), self.profile[:k], {
            "long_name": "mean of c_x = v_x - shear_rate (y - L/2) over the particles of a slab, "
                         "at the end of each record window", "units": "length time-1"})
        accel, accel_time, snapshots, snapshot_time = self._arrays()
        ds["accel_x"] = ("sample", accel.ravel(), {
            "long_name": "x acceleration of every particle, every accel_every steps",
            "units": "length time-2", "normalised": 0})
        ds["sample_time"] = ("sample", np.repeat(accel_time, self.n_particles), {"units": "time"})
        if snapshot_time.size:
            for f, name in enumerate(SNAPSHOT_FIELDS):
                ds[f"snapshot_{name}"] = (("snapshot", "particle"), snapshots[:, f, :])
            ds = ds.assign_coords(snapshot_time=("snapshot", snapshot_time))
        return ds


def shear(state: xr.Dataset, params: Params | None = None, *, steps: int,
          sample_every: int = 100, accel_every: int = 1000, snapshot_every: int = 0,
          dt_factor: float = 1.0, progress: bool = True, inputs=(),
          checkpoint: Checkpointer | None = None,
          limits: HealthLimits = HealthLimits()) -> xr.Dataset:
    """Shear a relaxed ``state`` under Lees-Edwards boundaries and record the stress.

    ``params`` defaults to the state's own (:func:`state_params`); its model
    part (n_side, kappa, mach, gamma, rho0, box_length) must match the state.
    The imposed profile u_x = shear_rate (y - L/2) is added to the state's
    velocities (after removing their mean). Every ``sample_every`` steps the
    means over those steps of P_xy_kin, P_xy_pot, P_xy_diss and the other
    SERIES_UNITS observables are recorded, and the mean peculiar velocity c_x in
    PROFILE_BINS slabs of y (the deviation of <v_x>(y) from the imposed profile,
    at the end of each window); every ``accel_every`` steps (0: never)
    a_x of all particles; every ``snapshot_every`` steps (0: never) the fields.
    ``inputs`` are paths whose sha256 goes into the provenance (the state file).
    With a ``checkpoint``, the run saves itself periodically and on SIGTERM or
    SIGINT (then raises :class:`~sph.checkpoint.RunInterrupted`), and resumes
    from it bit for bit. A run that leaves ``limits`` (or produces NaN) raises
    :class:`SimulationError` with a diagnosis and the partial series.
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
    run = {"steps": steps, "sample_every": sample_every, "accel_every": accel_every,
           "snapshot_every": snapshot_every, "dt_factor": dt_factor}
    config = {**params.as_attrs(), **step.as_attrs(), **run}
    x, y = state["x"].values, state["y"].values
    checkpoint = checkpoint or Checkpointer()
    checkpoint.identity = _identity(config, x, y, state["vx"].values, state["vy"].values)
    saved = checkpoint.load()
    n_records = steps // sample_every
    if saved is None:
        vx = state["vx"].values - state["vx"].values.mean()
        vy = state["vy"].values - state["vy"].values.mean()
        vx = vx + streaming_velocity(y, params.shear_rate, params.box_length)
        engine = Integrator(params, x, y, vx, vy, eta0=params.eta0, shear_rate=params.shear_rate)
        earlier_wall = 0.0
    else:
        engine = Integrator.restore(params, params.eta0, params.shear_rate, saved)
        started, earlier_wall = saved["time_start"], saved["wall_seconds"]
    rec = _Recorder(n_records, params.n_particles, PROFILE_BINS, saved)
    report = Progress(steps, f"shear eta0={params.eta0:g} Ma={params.mach:g}", enabled=progress)

    def finished(status: str, **extra) -> xr.Dataset:
        ds = rec.dataset(sample_every, step.dt, params.box_length)
        ds.attrs = {"sph_kind": "series", "status": status, **config,
                    "dt_limit_force_min": rec.dt_force_min, "dt_limit_flow_min": rec.dt_flow_min,
                    "dt_limit_friction_min": rec.dt_friction_min,
                    "dt_within_run_limits": int(step.dt <= min(rec.dt_force_min, rec.dt_flow_min,
                                                               rec.dt_friction_min)),
                    "neighbour_rebuilds": engine.rebuilds, "resumed": int(saved is not None),
                    "state_config_sha256": state.attrs.get("config_sha256", "unknown"),
                    "state_git_commit": state.attrs.get("git_commit", "unknown"), **extra,
                    **provenance_attrs(config, inputs=inputs, started=started,
                                       wall_seconds=earlier_wall + time.perf_counter() - wall,
                                       what="SPH shear stress time series (Lees-Edwards)")}
        return ds

    with deferred_signals() as stop:
        while rec.done < n_records:
            values = observables(engine.advance(sample_every, step.dt), params.mass,
                                 params.volume, params.n_particles)
            ax, ay = engine.accelerations()
            a_max = float(np.sqrt(ax**2 + ay**2).max())
            cx, cy = engine.peculiar_velocities()
            rec.dt_force_min = min(rec.dt_force_min, force_limit(params.h, a_max))
            rec.dt_flow_min = min(rec.dt_flow_min,
                                  flow_limit(params.h, float(np.sqrt(cx**2 + cy**2).max())))
            rec.dt_friction_min = min(rec.dt_friction_min, friction_limit(engine.friction_rate()))
            problem = _diagnose(engine, step, limits, rec.dt_force_min)
            if problem or not all(math.isfinite(v) for v in values.values()):
                problem = problem or f"at step {engine.steps}: non-finite stress {values}"
                raise SimulationError(f"shear run failed {problem}",
                                      partial=finished("failed", failure=problem))
            for name in SERIES_UNITS:
                rec.series[name][rec.done] = values[name]
            rec.record_profile(engine.y, cx, params.box_length)
            rec.done += 1
            if accel_every and engine.steps % accel_every == 0:
                rec.accel.append(engine.by_id(ax).astype(np.float32))
                rec.accel_time.append(engine.time)
            if snapshot_every and engine.steps % snapshot_every == 0:
                rec.snapshots.append(np.array([engine.by_id(v) for v in (
                    engine.x, engine.y, cx, cy, ax, ay, params.mass * engine.d)]))
                rec.snapshot_time.append(engine.time)
            eta_total = -sum(values[f"P_xy_{p}"] for p in ("kin", "pot", "diss"))
            report.update(engine.steps, f"eta_total/eta0 = "
                          f"{eta_total / (params.shear_rate * params.eta0):.3g}")
            if stop.requested or checkpoint.due(engine.steps):
                checkpoint.save({**engine.save(), **rec.save(), "time_start": started,
                                 "wall_seconds": earlier_wall + time.perf_counter() - wall},
                                engine.steps)
                if stop.requested:
                    raise RunInterrupted(stop.requested, checkpoint.path)
    return finished("complete")
