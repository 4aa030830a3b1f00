"""Shear-wave decay: the viscosity a flow feels, independently of the stress tensor.

In a plain periodic box (no Lees-Edwards shear) a relaxed state is given the
transverse velocity v_x = A sin(k y), k = 2 pi / L. The incompressible
Navier-Stokes equations make it decay as A(t) = A exp(-eta k^2 t / rho0), so the
decay rate gives an effective viscosity eta_eff = rho0 rate / k^2 that includes
every implicit contribution. The wave's amplitude is the projection
A(t) = (2/N) sum_i v_x,i sin(k y_i) (and its cosine partner, which shows a
drift of the phase). Where the particle arrangement responds elastically
(small eta0: the background pressure from the self term gives it a shear
modulus) the amplitude oscillates instead of decaying;
:func:`sph.analysis.statistics.fit_decay` detects that and says where the fit is valid.
"""

import math

import numpy as np
import xarray as xr

from ..engine.integrate import Integrator
from ..errors import ParameterError, SimulationError, positive_int
from .checkpoint import Checkpointer
from .engine_setup import engine_setup
from .loop import RunLoop
from .params import Params
from .timestep import TimeStep, choose_time_step


def shear_wave(state: xr.Dataset, params: Params, *, amplitude: float = 0.01,
               decay_times: float = 1.5, sample_every: int = 10, max_steps: int = 40_000,
               progress: bool = True, inputs=(),
               checkpoint: Checkpointer | None = None) -> xr.Dataset:
    """Let a transverse wave of amplitude ``amplitude`` c_s decay in a periodic box.

    The run lasts ``decay_times`` decay times rho0 / (eta0 k^2) of the input
    viscosity, at most ``max_steps`` steps; every ``sample_every`` steps it
    records the amplitudes of sin(k y) and cos(k y) in v_x. With a ``checkpoint``,
    the run saves itself and resumes as :func:`sph.run.shear.shear` does.
    """
    if params.dimension != 2:
        raise ParameterError(f"dimension = {params.dimension} is not allowed for the shear wave: "
                             "it is measured in 2D only (its 3D run is not written yet)")
    if not (math.isfinite(amplitude) and 0 < amplitude < 1):
        raise ParameterError(f"amplitude = {amplitude!r} is not allowed: "
                             "0 < amplitude < 1 (units of c_s)")
    if not (math.isfinite(decay_times) and decay_times > 0):
        raise ParameterError(f"decay_times = {decay_times!r} is not allowed: must be > 0")
    sample_every = positive_int("sample_every", sample_every)
    max_steps = positive_int("max_steps", max_steps, minimum=2 * sample_every)
    step = choose_time_step(params)
    k = 2 * math.pi / params.box_length
    decay_time = params.rho0 / (params.eta0 * k * k)
    n_records = max(2, min(max_steps, math.ceil(decay_times * decay_time / step.dt))
                    // sample_every)
    config = {**params.as_attrs(), **step.as_attrs(), "amplitude": amplitude,
              "decay_times": decay_times, "sample_every": sample_every, "wave_number": k,
              "decay_time_input": decay_time}
    return _WaveRun(state, params, step, config, n_records, inputs=inputs,
                    checkpoint=checkpoint, progress=progress).run()


class _WaveRun(RunLoop):
    """``n_records`` blocks of ``sample_every`` steps in a periodic box from the state with
    the wave added, each recording the wave's amplitudes (``config``: :func:`shear_wave`'s)."""

    def __init__(self, state: xr.Dataset, params: Params, step: TimeStep, config: dict,
                 n_records: int, **loop):
        self.step, self.k, self.n_records = step, config["wave_number"], n_records
        self.sample_every = config["sample_every"]
        y = state["y"].values
        vx = (state["vx"].values - state["vx"].values.mean()
              + config["amplitude"] * params.c_s * np.sin(self.k * y))
        vx -= vx.mean()
        self.initial = (state["x"].values, y, vx, state["vy"].values - state["vy"].values.mean())
        self.amplitudes = {"sin": np.full(n_records + 1, np.nan),
                           "cos": np.full(n_records + 1, np.nan)}
        self.done = 0
        super().__init__(engine_setup(params.replace(boundary="periodic")), config,
                         max_steps=n_records * self.sample_every,
                         label=f"wave eta0={params.eta0:g}",
                         title="SPH shear-wave decay (periodic box)",
                         identity_arrays=self.initial, **loop)

    def _project(self, engine: Integrator) -> None:
        """The amplitudes (2/N) sum v_x sin(k y) and (2/N) sum v_x cos(k y) now."""
        self.amplitudes["sin"][self.done] = 2 * np.mean(engine.vx * np.sin(self.k * engine.y))
        self.amplitudes["cos"][self.done] = 2 * np.mean(engine.vx * np.cos(self.k * engine.y))

    def start(self) -> Integrator:
        engine = Integrator(self.setup, *self.initial)
        self._project(engine)
        return engine

    def load(self, saved: dict) -> None:
        for name, values in self.amplitudes.items():
            values[:] = saved[f"amplitude_{name}"]
        self.done = int(saved["records_done"])

    def records(self) -> dict:
        return {**{f"amplitude_{name}": values for name, values in self.amplitudes.items()},
                "records_done": self.done}

    def advance(self) -> None:
        self.engine.advance(self.sample_every, self.step.dt)
        self.done += 1
        self._project(self.engine)
        if not math.isfinite(self.amplitudes["sin"][self.done]):
            raise SimulationError(f"shear wave blew up at step {self.engine.steps} "
                                  f"(dt = {self.step.dt:.3g})")

    def stop_reason(self) -> str | None:
        return "steps" if self.done == self.n_records else None

    def output(self, stop_reason: str) -> xr.Dataset:
        times = np.arange(self.n_records + 1) * self.sample_every * self.step.dt
        ds = xr.Dataset({f"amplitude_{name}": ("time", values, {
            "units": "length time-1", "long_name": f"(2/N) sum v_x {name}(k y)"})
            for name, values in self.amplitudes.items()},
            coords={"time": ("time", times, {"units": "time"})})
        ds.attrs = {"sph_kind": "wave", **self.config}
        return ds
