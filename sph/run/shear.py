"""The sheared production run: Lees-Edwards shear from a relaxed state, recorded
as a *series* (the stress parts and other observables in time, acceleration
samples, the mean velocity profile, optional field snapshots).

This module holds the run's physics: what it starts from, what it records after each
block of steps (:class:`sph.run.shear_records.ShearRecords`), its health checks and
when it stops; :class:`sph.run.loop.RunLoop` holds the checkpoints, signals, progress
and provenance, and :class:`sph.engine.integrate.Integrator` the stepping.
"""

import math
from collections.abc import Callable

import numpy as np
import xarray as xr

from ..data.contract import FINAL_STATE, PROFILE_BINS, STATE_3D, STATE_MODEL
from ..engine.box import streaming_velocity
from ..engine.integrate import Integrator
from ..engine.stress import observables
from ..errors import FileContractError, ParameterError, SimulationError, positive_int
from .checkpoint import Checkpointer
from .engine_setup import engine_setup
from .health import HealthLimits, diagnose
from .loop import RunLoop
from .params import Params
from .relax import state_params
from .shear_records import ShearRecords
from .timestep import TimeStep, choose_time_step


def _same_model(params: Params, own: Params, whose: str) -> None:
    """Refuse ``params`` unless its model (:data:`STATE_MODEL`) is ``own``; ``whose`` ends
    the message."""
    for name in STATE_MODEL:
        asked, given = getattr(params, name), getattr(own, name)
        if asked != given if isinstance(asked, str) else not math.isclose(asked, given):
            raise ParameterError(f"{name} = {asked!r} does not match {given!r} {whose}")


def state_names(params: Params) -> tuple:
    """The particle arrays of a state of ``params``: x, y, vx, vy, and z, vz in 3D."""
    return FINAL_STATE + (STATE_3D if params.dimension == 3 else ())


def _start(state: xr.Dataset, continue_from: xr.Dataset | None, params: Params):
    """(x, y, vx, vy[, z, vz], time, how) a run starts from: the end of ``continue_from``, a
    complete series of this model, lab-frame velocities and the time of its
    Lees-Edwards images included ("continued"); else the relaxed ``state`` ("relaxed",
    at time 0, velocities made lab-frame by the caller)."""
    names = state_names(params)
    if continue_from is None or continue_from.attrs.get("status") != "complete":
        return (*(state[v].values for v in names), 0.0, "relaxed")
    _same_model(params, state_params(continue_from), "of the series to continue: a run "
                "continues one of its own model")
    missing = [f"final_{v}" for v in names if f"final_{v}" not in continue_from]
    if missing or "final_time" not in continue_from.attrs:
        raise FileContractError(f"the series to continue has no final state "
                                f"({', '.join(missing) or 'final_time'}): it was written by an "
                                "older version; run it again")
    final = [continue_from[f"final_{v}"].values for v in names]
    if not all(v.size == params.n_particles for v in final):
        raise FileContractError(f"the series to continue has {final[0].size} particles, but "
                                f"n_side = {params.n_side} needs {params.n_particles}")
    return (*final, float(continue_from.attrs["final_time"]), "continued")


def shear(state: xr.Dataset, params: Params | None = None, *, steps: int,
          sample_every: int = 100, accel_every: int = 1000, snapshot_every: int = 0,
          stress_every: int = 1, dt_factor: float = 1.0,
          continue_from: xr.Dataset | None = None,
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
    at the end of each window); the stress (all the observables of a record) is summed at
    every ``stress_every``-th step of the run, or at every step while the flow is kinetic
    (:meth:`sph.engine.integrate.Integrator.advance`); every ``accel_every`` steps (0: never)
    a_x and c_x of all particles and the histogram of pair distances (g(r)); every
    ``snapshot_every`` steps (0: never) the fields.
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
    steps, sample_every, accel_every, snapshot_every, check_every = schedule(
        steps, sample_every, accel_every, snapshot_every, check_every, stop_when)
    stress_every = stress_interval(stress_every, sample_every)
    own = state_params(state)
    params = own if params is None else params
    _same_model(params, own, "of the state: relax a state with these parameters")
    if not (math.isfinite(dt_factor) and 0 < dt_factor <= 1):
        raise ParameterError(f"dt_factor = {dt_factor!r} is not allowed: 0 < dt_factor <= 1")
    absent = [v for v in state_names(params) if v not in state]
    if absent:
        raise FileContractError(f"the state has no {', '.join(absent)}, which a "
                                f"{params.dimension}D run starts from")
    if snapshot_every and params.dimension == 3:
        raise ParameterError(f"snapshot_every = {snapshot_every} is not allowed in 3D: the "
                             "field snapshots are maps of the 2D flow; 0 records none")
    if not all(state[v].size == params.n_particles for v in state_names(params)):
        raise FileContractError(f"the state has {state['x'].size} particles, but its n_side = "
                                f"{params.n_side} needs {params.n_particles}")
    run = {"steps": steps, "sample_every": sample_every, "stress_every": stress_every,
           "accel_every": accel_every, "snapshot_every": snapshot_every, "dt_factor": dt_factor,
           **({"stop_when": getattr(stop_when, "description", None)
               or getattr(stop_when, "__qualname__", type(stop_when).__name__),
               "check_every": check_every} if stop_when is not None else {})}
    return _ShearRun(state, params, choose_time_step(params, factor=dt_factor), run,
                     _start(state, continue_from, params), stop_when, limits, inputs=inputs,
                     checkpoint=checkpoint, progress=progress).run()


def schedule(steps, sample_every, accel_every, snapshot_every, check_every, stop_when,
             names: dict | None = None):
    """(steps, sample_every, accel_every, snapshot_every, check_every) as ints, each a
    multiple of sample_every; check_every 0 with a ``stop_when`` becomes a tenth of
    ``steps``. A refusal names each value as ``names`` does (the config check's keys),
    else by its option's name."""
    label = lambda name: (names or {}).get(name, name)
    steps = positive_int(label("steps"), steps)
    sample_every = positive_int(label("sample_every"), sample_every)
    accel_every = positive_int(label("accel_every"), accel_every, minimum=0)
    snapshot_every = positive_int(label("snapshot_every"), snapshot_every, minimum=0)
    check_every = positive_int(label("check_every"), check_every, minimum=0)
    if stop_when is not None and not check_every:
        check_every = max(sample_every, steps // 10 // sample_every * sample_every)
    for name, every in (("steps", steps), ("accel_every", accel_every),
                        ("snapshot_every", snapshot_every), ("check_every", check_every)):
        if every % sample_every:
            raise ParameterError(f"{label(name)} = {every} is not allowed: it must be a "
                                 f"multiple of {label('sample_every')} = {sample_every}")
    return steps, sample_every, accel_every, snapshot_every, check_every


def stress_interval(stress_every, sample_every: int, names: dict | None = None) -> int:
    """``stress_every`` as an int that divides ``sample_every`` (so that every record sums
    the same steps); a refusal names the keys as ``names`` does, else by the options' names."""
    label = lambda name: (names or {}).get(name, name)
    stress_every = positive_int(label("stress_every"), stress_every)
    if sample_every % stress_every:
        raise ParameterError(f"{label('stress_every')} = {stress_every} is not allowed: it must "
                             f"divide {label('sample_every')} = {sample_every}")
    return stress_every


class _ShearRun(RunLoop):
    """Blocks of ``sample_every`` steps under Lees-Edwards shear, each recorded, from
    ``start`` ((x, y, vx, vy[, z, vz], time, how): :func:`_start`); ``run`` is the schedule
    (:func:`shear`'s keywords)."""

    def __init__(self, state: xr.Dataset, params: Params, step: TimeStep, run: dict, start,
                 stop_when, limits: HealthLimits, **loop):
        self.params, self.step, self.stop_when, self.limits = params, step, stop_when, limits
        self.sample_every, self.accel_every = run["sample_every"], run["accel_every"]
        self.stress_every = run["stress_every"]
        self.snapshot_every, self.check_every = run["snapshot_every"], run.get("check_every", 0)
        *self.initial, self.start_time, how = start
        self.n_records = run["steps"] // self.sample_every
        self.recorded = ShearRecords(self.n_records, params.n_particles, PROFILE_BINS)
        self.window_means = {}
        self.state_provenance = {
            "state_config_sha256": state.attrs.get("config_sha256", "unknown"),
            "state_git_commit": state.attrs.get("git_commit", "unknown")}
        super().__init__(engine_setup(params),
                         {**params.as_attrs(), **step.as_attrs(), **run, "start": how},
                         max_steps=run["steps"],
                         label=f"shear eta0={params.eta0:g} Ma={params.mach:g}",
                         title="SPH shear stress time series (Lees-Edwards)",
                         identity_arrays=tuple(self.initial), **loop)

    def start(self) -> Integrator:
        arrays = dict(zip(state_names(self.params), self.initial))
        positions = [arrays[a] for a in "xyz"[:self.params.dimension]]
        velocities = [arrays[f"v{a}"] for a in "xyz"[:self.params.dimension]]
        if self.config["start"] == "relaxed":
            velocities = [v - v.mean() for v in velocities]
            velocities[0] = velocities[0] + streaming_velocity(positions[1], self.params.shear_rate,
                                                               self.params.box_length)
        return Integrator.of(self.setup, positions, velocities, time=self.start_time)

    def load(self, saved: dict) -> None:
        self.recorded = ShearRecords(self.n_records, self.params.n_particles, PROFILE_BINS, saved)

    def records(self) -> dict:
        return self.recorded.save()

    def advance(self) -> None:
        engine, params, recorded = self.engine, self.params, self.recorded
        obs = engine.advance(self.sample_every, self.step.dt, self.stress_every)
        values = observables(obs, params.mass, params.volume, params.n_particles,
                             params.dimension)
        a = engine.accelerations()
        c = engine.peculiar_velocities()
        recorded.meet_limits(params.h, float(np.sqrt(sum(v**2 for v in a)).max()),
                             float(np.sqrt(sum(v**2 for v in c)).max()), engine.friction_rate())
        problem = diagnose(engine, params, self.step, self.limits, recorded.dt_force_min)
        if problem or not all(math.isfinite(v) for v in values.values()):
            problem = problem or f"at step {engine.steps}: non-finite stress {values}"
            raise SimulationError(f"shear run failed {problem}", partial=self.with_provenance(
                self._series("failed", failure=problem)))
        recorded.record_window(values, engine.y, c[0], params.box_length)
        since_start = engine.time - self.start_time
        if self.accel_every and engine.steps % self.accel_every == 0:
            recorded.record_samples(engine.by_id(a[0]), engine.by_id(c[0]),
                                    engine.pair_distances(), since_start, params.h)
        if self.snapshot_every and engine.steps % self.snapshot_every == 0:  # 2D only
            recorded.record_snapshot(np.array([engine.by_id(v) for v in (
                engine.x, engine.y, *c, *a, params.mass * engine.d)]), since_start)
        self.window_means = values

    def note(self) -> str:
        eta_total = -sum(self.window_means[f"P_xy_{p}"] for p in ("kin", "pot", "diss"))
        return f"eta_total/eta0 = {eta_total / (self.params.shear_rate * self.params.eta0):.3g}"

    def stop_reason(self) -> str | None:
        if self.recorded.done == self.n_records:
            return "steps"
        if self.stop_when is None or self.engine.steps % self.check_every:
            return None
        so_far = self.recorded.dataset(self.sample_every, self.step.dt, self.params.box_length,
                                       self.params.h)
        so_far.attrs = dict(self.config)
        reason = self.stop_when(so_far)
        return str(reason) if reason else None

    def _series(self, status: str, **extra) -> xr.Dataset:
        """The records as a series of ``status`` (complete or failed), its provenance aside."""
        ds = self.recorded.dataset(self.sample_every, self.step.dt, self.params.box_length,
                                   self.params.h)
        ds.attrs = {"sph_kind": "series", "status": status, **self.config,
                    **self.recorded.limit_attrs(self.step.dt),
                    "neighbour_rebuilds": self.engine.rebuilds,
                    "stress_summed_steps": self.engine.summed_steps, "resumed": int(self.resumed),
                    **self.state_provenance, **extra,
                    **({"final_time": self.engine.time} if status == "complete" else {})}
        return ds

    def output(self, stop_reason: str) -> xr.Dataset:
        series = self._series("complete", stop_reason=stop_reason, steps_run=self.engine.steps)
        for name in state_names(self.params):  # where a run at dt/2 continues from
            series[f"final_{name}"] = ("particle", self.engine.by_id(getattr(self.engine, name)), {
                "long_name": f"{name} of every particle at the end of the run, by label"})
        return series
