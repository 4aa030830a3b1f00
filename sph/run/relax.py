"""The relaxation prerun: a perturbed square lattice, without shear, into a
disordered and calm *state* (positions and velocities to start a run from).
"""

import math
import time

import numpy as np
import xarray as xr

from ..data.contract import STATE_MODEL
from ..data.provenance import now, provenance_attrs
from ..engine.integrate import Integrator
from ..errors import (FileContractError, ParameterError, RelaxationError, RunInterrupted,
                      SimulationError, positive_int)
from .checkpoint import Checkpointer, deferred_signals, run_identity
from .engine_setup import engine_setup
from .health import HealthLimits, diagnose
from .lattice import lattice_order, perturbed_lattice
from .params import Params
from .progress import Progress
from .timestep import choose_time_step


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
    max_steps = positive_int("max_steps", max_steps)
    started, wall = now(), time.perf_counter()
    step = choose_time_step(params, eta0=eta0)
    cycle = max(10, math.ceil(cycle_sound_times * params.spacing / (params.c_s * step.dt)))
    if max_steps < cycle:
        raise ParameterError(f"max_steps = {max_steps} is not allowed: the relaxation is judged "
                             f"after each cycle of {cycle} steps, so at least {cycle} are needed")
    # the state records the model, not how it was relaxed (eta0, dt, boundary)
    model = {k: v for k, v in params.as_attrs().items() if k not in ("eta0", "dt", "boundary")}
    unsheared = params.replace(eta0=eta0, boundary="periodic")
    settings = {"relax_eta0": eta0, "relax_displacement": displacement,
                "relax_order_tol": order_tol, "relax_calm_tol": calm_tol,
                "relax_cycle_steps": cycle, "relax_max_steps": max_steps,
                "relax_dt": step.dt, "relax_dt_source": step.source}
    checkpoint = checkpoint or Checkpointer()
    checkpoint.identity = run_identity({**model, **settings})
    saved = checkpoint.load()
    n = params.n_particles
    if saved is None:
        x, y = perturbed_lattice(params, displacement, np.random.default_rng(params.seed))
        zero = np.zeros_like(x)
        engine = Integrator(engine_setup(unsheared), x, y, zero, zero)
        history = {"lattice_order": [], "v_rms": []}
        earlier_wall = 0.0
    else:
        with checkpoint.reading():
            engine = Integrator.restore(engine_setup(unsheared), saved)
            history = {k: list(saved[k]) for k in ("lattice_order", "v_rms")}
            started, earlier_wall = saved["time_start"], saved["wall_seconds"]
    report = Progress(max_steps, "relax", enabled=progress)
    with deferred_signals() as stop:
        while not (history["v_rms"] and history["lattice_order"][-1] * n < order_tol
                   and history["v_rms"][-1] < calm_tol * params.c_s):
            if engine.steps + cycle > max_steps:
                raise RelaxationError(
                    f"relaxation not reached in max_steps = {max_steps}: lattice order S N = "
                    f"{history['lattice_order'][-1] * n:.3g} (need < {order_tol:g}), v_rms / "
                    f"c_s = {history['v_rms'][-1] / params.c_s:.3g} (need < {calm_tol:g}); "
                    "raise max_steps or eta0")
            engine.vx[:] = 0.0
            engine.vy[:] = 0.0
            engine.advance(cycle, step.dt)
            problem = diagnose(engine, unsheared, step, HealthLimits(), math.inf)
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
    missing = [name for name in STATE_MODEL if name not in state.attrs]
    if missing:  # a default would run another model without a word
        raise FileContractError(f"the state has no attribute {', '.join(missing)}: the model "
                                f"of a state is fixed by {', '.join(STATE_MODEL)}")
    try:
        own = Params.from_attrs(state.attrs)
    except (TypeError, ValueError) as err:  # a hand-edited attribute: not a number
        if isinstance(err, ParameterError):
            raise
        raise FileContractError(f"the state's model attributes are not valid: {err}") from None
    return own.replace(**changes)
