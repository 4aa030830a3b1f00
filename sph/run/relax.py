"""The relaxation prerun: a perturbed square (cubic, in 3D) lattice, without shear, into a
disordered and calm *state* (positions and velocities to start a run from).
"""

import math

import numpy as np
import xarray as xr

from ..data.contract import FINAL_STATE, MODEL_DEFAULTS, STATE_3D, STATE_MODEL
from ..engine.integrate import Integrator
from ..errors import (FileContractError, ParameterError, RelaxationError, SimulationError,
                      positive_int)
from .checkpoint import Checkpointer
from .engine_setup import engine_setup
from .health import HealthLimits, diagnose
from .lattice import lattice_order, perturbed_lattice
from .loop import RunLoop
from .params import Params
from .timestep import TimeStep, choose_time_step


def relaxation_settings(params: Params, *, eta0: float = 0.1, displacement: float = 3.0,
                        order_tol: float = 10.0, calm_tol: float = 1e-3,
                        cycle_sound_times: float = 10.0,
                        max_steps: int = 200_000) -> tuple[TimeStep, dict]:
    """The relaxation's time step and settings, each option checked: the one place that
    :func:`relax` and the campaign's config check (``relax.eta0``, ``relax.max_steps``)
    refuse a relaxation that cannot run, naming the option (at least one cycle of steps)."""
    if not (math.isfinite(eta0) and eta0 > 0):
        raise ParameterError(f"relaxation eta0 = {eta0!r} is not allowed: eta0 must be > 0")
    if not (math.isfinite(displacement) and displacement > 0):
        raise ParameterError(f"displacement = {displacement!r} is not allowed: > 0 spacings")
    for name, value in (("order_tol", order_tol), ("calm_tol", calm_tol),
                        ("cycle_sound_times", cycle_sound_times)):
        if not (math.isfinite(value) and value > 0):
            raise ParameterError(f"{name} = {value!r} is not allowed: must be > 0")
    max_steps = positive_int("max_steps", max_steps)
    step = choose_time_step(params, eta0=eta0)
    cycle = max(10, math.ceil(cycle_sound_times * params.spacing / (params.c_s * step.dt)))
    if max_steps < cycle:
        raise ParameterError(f"max_steps = {max_steps} is not allowed: the relaxation is judged "
                             f"after each cycle of {cycle} steps, so at least {cycle} are needed")
    return step, {"relax_eta0": eta0, "relax_displacement": displacement,
                  "relax_order_tol": order_tol, "relax_calm_tol": calm_tol,
                  "relax_cycle_steps": cycle, "relax_max_steps": max_steps,
                  "relax_dt": step.dt, "relax_dt_source": step.source}


def relax(params: Params, *, eta0: float = 0.1, displacement: float = 3.0,
          order_tol: float = 10.0, calm_tol: float = 1e-3, cycle_sound_times: float = 10.0,
          max_steps: int = 200_000, progress: bool = True,
          checkpoint: Checkpointer | None = None) -> xr.Dataset:
    """Relax a perturbed square (cubic) lattice, without shear, into a disordered calm state.

    Every lattice site is moved uniformly within +-displacement/2 spacings;
    then cycles of ``cycle_sound_times`` sound crossings of one spacing are run
    at viscosity ``eta0``, each starting with the velocities set to zero. After
    each cycle the lattice order S (:func:`sph.run.lattice.lattice_order`) and the
    velocity level v_rms are measured; the run stops when S < order_tol / N
    (disordered: S is about 1/N without lattice memory) and v_rms < calm_tol c_s
    (calm: the configuration no longer releases energy). Measured on the default
    model: a displacement of one spacing relaxes part of the way back to the
    lattice (S N grows to about 50), three spacings stay disordered (S N < 2).
    Raises :class:`RelaxationError` if ``max_steps`` pass first. With a
    ``checkpoint``, the run saves itself and resumes as :func:`sph.run.shear.shear` does.
    """
    step, settings = relaxation_settings(
        params, eta0=eta0, displacement=displacement, order_tol=order_tol, calm_tol=calm_tol,
        cycle_sound_times=cycle_sound_times, max_steps=max_steps)
    return _Relaxation(params, step, settings, checkpoint=checkpoint, progress=progress).run()


class _Relaxation(RunLoop):
    """Cycles of ``relax_cycle_steps`` steps from zero velocities in a periodic box,
    until the lattice order and the velocity level are low (``settings``: those of
    :func:`relax`)."""

    def __init__(self, params: Params, step: TimeStep, settings: dict, **loop):
        self.params, self.step, self.settings = params, step, settings
        self.unsheared = params.replace(eta0=settings["relax_eta0"], boundary="periodic")
        self.history = {"lattice_order": [], "v_rms": []}
        # the state records the model, not how it was relaxed (eta0, dt, boundary)
        self.model = {k: v for k, v in params.as_attrs().items()
                      if k not in ("eta0", "dt", "boundary")}
        super().__init__(engine_setup(self.unsheared), {**self.model, **settings},
                         max_steps=settings["relax_max_steps"], label="relax",
                         title="Relaxed SPH state (no shear)", **loop)

    def start(self) -> Integrator:
        positions = perturbed_lattice(self.params, self.settings["relax_displacement"],
                                      np.random.default_rng(self.params.seed))
        return Integrator.of(self.setup, positions, [np.zeros_like(c) for c in positions])

    def load(self, saved: dict) -> None:
        self.history = {name: list(saved[name]) for name in self.history}

    def records(self) -> dict:
        return {name: np.array(values) for name, values in self.history.items()}

    def _order_times_n(self) -> float:
        """The last cycle's lattice order S times N (about 1 without lattice memory)."""
        return self.history["lattice_order"][-1] * self.params.n_particles

    def _v_rms_over_c_s(self) -> float:
        return self.history["v_rms"][-1] / self.params.c_s

    def advance(self) -> None:
        engine, cycle = self.engine, self.settings["relax_cycle_steps"]
        max_steps = self.settings["relax_max_steps"]
        if engine.steps + cycle > max_steps:
            raise RelaxationError(
                f"relaxation not reached in max_steps = {max_steps}: lattice order S N = "
                f"{self._order_times_n():.3g} (need < {self.settings['relax_order_tol']:g}), "
                f"v_rms / c_s = {self._v_rms_over_c_s():.3g} (need < "
                f"{self.settings['relax_calm_tol']:g}); raise max_steps or eta0")
        for v in engine.velocities:
            v[:] = 0.0
        engine.advance(cycle, self.step.dt)
        problem = diagnose(engine, self.unsheared, self.step, HealthLimits(), math.inf)
        if problem:
            raise SimulationError(f"relaxation failed {problem}")
        self.history["lattice_order"].append(lattice_order(engine.positions, self.params))
        self.history["v_rms"].append(float(np.sqrt(np.mean(sum(v**2 for v in engine.velocities)))))

    def note(self) -> str:
        return f"S N = {self._order_times_n():.2f}, v_rms/c_s = {self._v_rms_over_c_s():.2e}"

    def stop_reason(self) -> str | None:
        calm = (self._order_times_n() < self.settings["relax_order_tol"] and
                self.history["v_rms"][-1] < self.settings["relax_calm_tol"] * self.params.c_s)
        return "disordered and calm" if calm else None

    def provenance_config(self) -> dict:
        return {**self.config, "relax_steps": self.engine.steps,
                "relax_lattice_order_final": self.history["lattice_order"][-1],
                "relax_v_rms_final": self.history["v_rms"][-1]}

    def output(self, stop_reason: str) -> xr.Dataset:
        engine = self.engine
        variables = (*FINAL_STATE, *(STATE_3D if self.params.dimension == 3 else ()))
        ds = xr.Dataset(
            {name: ("particle", engine.by_id(getattr(engine, name)),
                    {"units": "length time-1" if name.startswith("v") else "length"})
             for name in variables},
            coords={"particle": np.arange(self.params.n_particles),
                    "cycle": np.arange(len(self.history["v_rms"]))})
        ds["relax_lattice_order"] = ("cycle", np.array(self.history["lattice_order"]),
                                     {"long_name": "lattice structure factor S after each cycle"})
        ds["relax_v_rms"] = ("cycle", np.array(self.history["v_rms"]), {
            "long_name": "rms velocity after each cycle", "units": "length time-1"})
        ds.attrs = {"sph_kind": "state", **self.provenance_config()}
        return ds


def state_params(state: xr.Dataset, **changes) -> Params:
    """The model parameters a state was relaxed with, with ``changes`` applied."""
    missing = [name for name in STATE_MODEL if name not in state.attrs
               and name not in MODEL_DEFAULTS]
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
