"""The sheared production run: Lees-Edwards shear from a relaxed state, recorded
as a *series* (the stress parts and other observables in time, acceleration
samples, the mean velocity profile, optional field snapshots).

The Python layer holds validation, recording, health checks, checkpoints and
progress; all stepping happens in :class:`sph.engine.integrate.Integrator`.
"""

import math
import time
from collections.abc import Callable

import numpy as np
import xarray as xr

from ..data.contract import (FINAL_STATE, PROFILE_BINS, RDF_BINS, SERIES_VARIABLES,
                             SNAPSHOT_FIELDS, STATE_MODEL)
from ..data.provenance import now, provenance_attrs
from ..engine.box import streaming_velocity
from ..engine.integrate import Integrator
from ..engine.stress import observables
from ..engine.timestep import flow_limit, force_limit, friction_limit
from ..errors import (FileContractError, ParameterError, RunInterrupted, SimulationError,
                      positive_int)
from .checkpoint import Checkpointer, deferred_signals, run_identity
from .engine_setup import engine_setup
from .health import HealthLimits, diagnose
from .params import Params
from .progress import Progress
from .relax import state_params
from .timestep import choose_time_step


class _Recorder:
    """The records of a sheared run: window means, a_x and c_x samples, pair counts,
    snapshots."""

    def __init__(self, n_records: int, n_particles: int, profile_bins: int,
                 saved: dict | None = None):
        self.series = {name: np.full(n_records, np.nan) for name in SERIES_VARIABLES}
        self.profile = np.full((n_records, profile_bins), np.nan)
        self.done = 0
        self.n_particles = n_particles
        self.accel, self.velocity, self.accel_time, self.pair_counts = [], [], [], []
        self.snapshots, self.snapshot_time = [], []
        self.dt_force_min = math.inf
        self.dt_flow_min = math.inf
        self.dt_friction_min = math.inf
        if saved is not None:
            for name in SERIES_VARIABLES:
                self.series[name][:] = saved[f"record_{name}"]
            self.profile[:] = saved["record_profile"]
            self.done = int(saved["records_done"])
            self.accel = list(saved["accel"])
            self.velocity = list(saved["velocity"])
            self.accel_time = list(saved["accel_time"])
            self.pair_counts = list(saved["pair_counts"])
            self.snapshots = list(saved["snapshots"])
            self.snapshot_time = list(saved["snapshot_time"])
            self.dt_force_min = float(saved["dt_force_min"])
            self.dt_flow_min = float(saved["dt_flow_min"])
            self.dt_friction_min = float(saved.get("dt_friction_min", math.inf))

    def _arrays(self):
        n, f = self.n_particles, len(SNAPSHOT_FIELDS)
        return (np.array(self.accel, np.float32).reshape(-1, n),
                np.array(self.velocity, np.float32).reshape(-1, n), np.array(self.accel_time),
                np.array(self.pair_counts, np.int32).reshape(-1, RDF_BINS),
                np.array(self.snapshots).reshape(-1, f, n), np.array(self.snapshot_time))

    def save(self) -> dict:
        accel, velocity, accel_time, pair_counts, snapshots, snapshot_time = self._arrays()
        return {**{f"record_{k}": v for k, v in self.series.items()},
                "record_profile": self.profile, "records_done": self.done,
                "accel": accel, "velocity": velocity, "accel_time": accel_time,
                "pair_counts": pair_counts, "snapshots": snapshots,
                "snapshot_time": snapshot_time, "dt_force_min": self.dt_force_min,
                "dt_flow_min": self.dt_flow_min, "dt_friction_min": self.dt_friction_min}

    def record_profile(self, y: np.ndarray, cx: np.ndarray, box_length: float) -> None:
        """Mean peculiar c_x in each slab of y, now: the deviation of <v_x>(y) from the
        imposed shear_rate (y - L/2)."""
        bins = self.profile.shape[1]
        slab = np.minimum((y * (bins / box_length)).astype(np.int64), bins - 1)
        self.profile[self.done] = (np.bincount(slab, cx, bins)
                                   / np.maximum(np.bincount(slab, minlength=bins), 1))

    def record_pairs(self, distances: np.ndarray, h: float) -> None:
        """Histogram of the pair distances inside h now, RDF_BINS bins over [0, h]."""
        self.pair_counts.append(np.histogram(distances, bins=RDF_BINS, range=(0.0, h))[0])

    def dataset(self, sample_every: int, dt: float, box_length: float, h: float) -> xr.Dataset:
        k = self.done
        times = (np.arange(k) + 1) * sample_every * dt
        bins = self.profile.shape[1]
        ds = xr.Dataset(coords={
            "time": ("time", times, {"units": "time",
                                     "long_name": "end of the averaging window of sample_every steps"}),
            "y_slab": ("y_slab", (np.arange(bins) + 0.5) * box_length / bins, {
                "units": "length", "long_name": "centre of the slab in y"})})
        for name, (long_name, units) in SERIES_VARIABLES.items():
            ds[name] = ("time", self.series[name][:k], {"long_name": long_name, "units": units,
                                                        "cell_methods": "time: mean"})
        ds["step"] = ("time", (np.arange(k) + 1) * sample_every)
        ds["vx_deviation"] = (("time", "y_slab"), self.profile[:k], {
            "long_name": "mean of c_x = v_x - shear_rate (y - L/2) over the particles of a slab, "
                         "at the end of each record window", "units": "length time-1"})
        accel, velocity, accel_time, pair_counts, snapshots, snapshot_time = self._arrays()
        ds["accel_x"] = ("sample", accel.ravel(), {
            "long_name": "x acceleration of every particle, every accel_every steps",
            "units": "length time-2", "normalised": 0})
        ds["velocity_x"] = ("sample", velocity.ravel(), {
            "long_name": "peculiar velocity c_x = v_x - shear_rate (y - L/2) of every particle, "
                         "every accel_every steps", "units": "length time-1", "normalised": 0})
        ds["sample_time"] = ("sample", np.repeat(accel_time, self.n_particles), {"units": "time"})
        edges = np.linspace(0.0, h, RDF_BINS + 1)
        ds["pair_count"] = (("rdf_time", "r_bin"), pair_counts, {
            "long_name": "pairs (each once) with r_ij in the bin, every accel_every steps "
                         f"({RDF_BINS} bins over [0, h])"})
        ds = ds.assign_coords(rdf_time=("rdf_time", accel_time, {"units": "time"}),
                              r_bin=("r_bin", 0.5 * (edges[1:] + edges[:-1]), {
                                  "units": "length", "long_name": "centre of the bin of r_ij"}))
        if snapshot_time.size:
            for f, name in enumerate(SNAPSHOT_FIELDS):
                ds[f"snapshot_{name}"] = (("snapshot", "particle"), snapshots[:, f, :])
            ds = ds.assign_coords(snapshot_time=("snapshot", snapshot_time))
        return ds


def _same_model(params: Params, own: Params, whose: str) -> None:
    """Refuse ``params`` unless its model (:data:`STATE_MODEL`) is ``own``; ``whose`` ends
    the message."""
    for name in STATE_MODEL:
        asked, given = getattr(params, name), getattr(own, name)
        if asked != given if isinstance(asked, str) else not math.isclose(asked, given):
            raise ParameterError(f"{name} = {asked!r} does not match {given!r} {whose}")


def _start(state: xr.Dataset, continue_from: xr.Dataset | None, params: Params):
    """(x, y, vx, vy, time, how) a run starts from: the end of ``continue_from``, a
    complete series of this model, lab-frame velocities and the time of its
    Lees-Edwards images included ("continued"); else the relaxed ``state`` ("relaxed",
    at time 0, velocities made lab-frame by the caller)."""
    if continue_from is None or continue_from.attrs.get("status") != "complete":
        return (state["x"].values, state["y"].values, state["vx"].values, state["vy"].values,
                0.0, "relaxed")
    _same_model(params, state_params(continue_from), "of the series to continue: a run "
                "continues one of its own model")
    missing = [f"final_{v}" for v in FINAL_STATE if f"final_{v}" not in continue_from]
    if missing or "final_time" not in continue_from.attrs:
        raise FileContractError(f"the series to continue has no final state "
                                f"({', '.join(missing) or 'final_time'}): it was written by an "
                                "older version; run it again")
    final = [continue_from[f"final_{v}"].values for v in FINAL_STATE]
    if not all(v.size == params.n_particles for v in final):
        raise FileContractError(f"the series to continue has {final[0].size} particles, but "
                                f"n_side = {params.n_side} needs {params.n_particles}")
    return (*final, float(continue_from.attrs["final_time"]), "continued")


def shear(state: xr.Dataset, params: Params | None = None, *, steps: int,
          sample_every: int = 100, accel_every: int = 1000, snapshot_every: int = 0,
          dt_factor: float = 1.0, continue_from: xr.Dataset | None = None,
          stop_when: Callable[[xr.Dataset], str | None] | None = None, check_every: int = 0,
          progress: bool = True, inputs=(), checkpoint: Checkpointer | None = None,
          limits: HealthLimits = HealthLimits()) -> xr.Dataset:
    """Shear a relaxed ``state`` under Lees-Edwards boundaries and record the stress.

    ``params`` defaults to the state's own (:func:`state_params`); its model
    part (n_side, kappa, kernel, mach, gamma, rho0, box_length) must match the state.
    The imposed profile u_x = shear_rate (y - L/2) is added to the state's
    velocities (after removing their mean). Every ``sample_every`` steps the
    means over those steps of P_xy_kin, P_xy_pot, P_xy_diss and the other
    SERIES_VARIABLES observables are recorded, and the mean peculiar velocity c_x in
    PROFILE_BINS slabs of y (the deviation of <v_x>(y) from the imposed profile,
    at the end of each window); every ``accel_every`` steps (0: never)
    a_x and c_x of all particles and the histogram of pair distances (g(r)); every ``snapshot_every`` steps (0: never) the fields.
    ``inputs`` are paths whose sha256 goes into the provenance (the state file).
    With ``continue_from``, a complete series of this model, the run starts where that
    one ended instead (its final positions, velocities and image offset; a continuity
    density starts again from the summation), as the time-step check's run at a
    smaller dt does; a series that failed has no end to continue from, and the run
    starts from ``state`` (the series says which: attribute ``start``). Times are
    counted from the run's start.
    With ``stop_when``, every ``check_every`` steps (0: every tenth of ``steps``) the run
    hands it the series so far, and stops early if it returns a reason (a run to a target
    precision: :class:`sph.analysis.precision.PreciseEnough`); ``steps`` is then the cap.
    Its ``description`` (else its name) goes into the run's configuration. The series says
    why it stopped (attribute ``stop_reason``: that reason, or ``steps``) and after how
    many steps (``steps_run``).
    With a ``checkpoint``, the run saves itself periodically and on SIGTERM or
    SIGINT (then raises :class:`~sph.errors.RunInterrupted`), and resumes
    from it bit for bit. A run that leaves ``limits`` (or produces NaN) raises
    :class:`SimulationError` with a diagnosis and the partial series.
    """
    steps = positive_int("steps", steps)
    sample_every = positive_int("sample_every", sample_every)
    accel_every = positive_int("accel_every", accel_every, minimum=0)
    snapshot_every = positive_int("snapshot_every", snapshot_every, minimum=0)
    check_every = positive_int("check_every", check_every, minimum=0)
    if stop_when is not None and not check_every:
        check_every = max(sample_every, steps // 10 // sample_every * sample_every)
    for name, every in (("steps", steps), ("accel_every", accel_every),
                        ("snapshot_every", snapshot_every), ("check_every", check_every)):
        if every % sample_every:
            raise ParameterError(f"{name} = {every} is not allowed: it must be a multiple of "
                                 f"sample_every = {sample_every}")
    own = state_params(state)
    params = own if params is None else params
    _same_model(params, own, "of the state: relax a state with these parameters")
    started, wall = now(), time.perf_counter()
    if not (math.isfinite(dt_factor) and 0 < dt_factor <= 1):
        raise ParameterError(f"dt_factor = {dt_factor!r} is not allowed: 0 < dt_factor <= 1")
    if not all(state[v].size == params.n_particles for v in ("x", "y", "vx", "vy")):
        raise FileContractError(f"the state has {state['x'].size} particles, but its n_side = "
                                f"{params.n_side} needs {params.n_particles}")
    step = choose_time_step(params, factor=dt_factor)
    run = {"steps": steps, "sample_every": sample_every, "accel_every": accel_every,
           "snapshot_every": snapshot_every, "dt_factor": dt_factor,
           **({"stop_when": getattr(stop_when, "description", None)
               or getattr(stop_when, "__qualname__", type(stop_when).__name__),
               "check_every": check_every} if stop_when is not None else {})}
    config = {**params.as_attrs(), **step.as_attrs(), **run}
    x, y, vx, vy, start_time, start = _start(state, continue_from, params)
    config["start"] = start
    checkpoint = checkpoint or Checkpointer()
    checkpoint.identity = run_identity(config, x, y, vx, vy)
    saved = checkpoint.load()
    n_records = steps // sample_every
    if saved is None:
        if start == "relaxed":
            vx, vy = vx - vx.mean(), vy - vy.mean()
            vx = vx + streaming_velocity(y, params.shear_rate, params.box_length)
        engine = Integrator(engine_setup(params), x, y, vx, vy, time=start_time)
        earlier_wall = 0.0
    else:
        with checkpoint.reading():
            engine = Integrator.restore(engine_setup(params), saved)
            started, earlier_wall = saved["time_start"], saved["wall_seconds"]
    with checkpoint.reading():
        rec = _Recorder(n_records, params.n_particles, PROFILE_BINS, saved)
    report = Progress(steps, f"shear eta0={params.eta0:g} Ma={params.mach:g}", enabled=progress)

    def finished(status: str, **extra) -> xr.Dataset:
        ds = rec.dataset(sample_every, step.dt, params.box_length, params.h)
        ds.attrs = {"sph_kind": "series", "status": status, **config,
                    "dt_limit_force_min": rec.dt_force_min, "dt_limit_flow_min": rec.dt_flow_min,
                    "dt_limit_friction_min": rec.dt_friction_min,
                    "dt_within_run_limits": int(step.dt <= min(rec.dt_force_min, rec.dt_flow_min,
                                                               rec.dt_friction_min)),
                    "neighbour_rebuilds": engine.rebuilds, "resumed": int(saved is not None),
                    "state_config_sha256": state.attrs.get("config_sha256", "unknown"),
                    "state_git_commit": state.attrs.get("git_commit", "unknown"), **extra,
                    **({"final_time": engine.time} if status == "complete" else {}),
                    **provenance_attrs(config, inputs=inputs, started=started,
                                       wall_seconds=earlier_wall + time.perf_counter() - wall,
                                       what="SPH shear stress time series (Lees-Edwards)")}
        return ds

    stop_reason = "steps"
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
            problem = diagnose(engine, params, step, limits, rec.dt_force_min)
            if problem or not all(math.isfinite(v) for v in values.values()):
                problem = problem or f"at step {engine.steps}: non-finite stress {values}"
                raise SimulationError(f"shear run failed {problem}",
                                      partial=finished("failed", failure=problem))
            for name in SERIES_VARIABLES:
                rec.series[name][rec.done] = values[name]
            rec.record_profile(engine.y, cx, params.box_length)
            rec.done += 1
            if accel_every and engine.steps % accel_every == 0:
                rec.accel.append(engine.by_id(ax).astype(np.float32))
                rec.velocity.append(engine.by_id(cx).astype(np.float32))
                rec.accel_time.append(engine.time - start_time)
                rec.record_pairs(engine.pair_distances(), params.h)
            if snapshot_every and engine.steps % snapshot_every == 0:
                rec.snapshots.append(np.array([engine.by_id(v) for v in (
                    engine.x, engine.y, cx, cy, ax, ay, params.mass * engine.d)]))
                rec.snapshot_time.append(engine.time - start_time)
            eta_total = -sum(values[f"P_xy_{p}"] for p in ("kin", "pot", "diss"))
            report.update(engine.steps, f"eta_total/eta0 = "
                          f"{eta_total / (params.shear_rate * params.eta0):.3g}")
            # before a checkpoint, so that a resumed run tests where this one would have
            if stop_when is not None and rec.done < n_records and engine.steps % check_every == 0:
                so_far = rec.dataset(sample_every, step.dt, params.box_length, params.h)
                so_far.attrs = dict(config)
                reason = stop_when(so_far)
                if reason:
                    stop_reason = str(reason)
                    break
            if stop.requested or checkpoint.due(engine.steps):
                checkpoint.save({**engine.save(), **rec.save(), "time_start": started,
                                 "wall_seconds": earlier_wall + time.perf_counter() - wall},
                                engine.steps)
                if stop.requested:
                    raise RunInterrupted(stop.requested, checkpoint.path)
    series = finished("complete", stop_reason=stop_reason, steps_run=engine.steps)
    for name in FINAL_STATE:  # where a run at a smaller dt continues from (continue_from)
        series[f"final_{name}"] = ("particle", engine.by_id(getattr(engine, name)), {
            "long_name": f"{name} of every particle at the end of the run, by label"})
    return series
