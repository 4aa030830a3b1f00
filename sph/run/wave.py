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
import time

import numpy as np
import xarray as xr

from ..data.provenance import now, provenance_attrs
from ..engine.integrate import Integrator
from ..errors import ParameterError, SimulationError, positive_int
from .engine_setup import engine_setup
from .params import Params
from .progress import Progress
from .timestep import choose_time_step


def shear_wave(state: xr.Dataset, params: Params, *, amplitude: float = 0.01,
               decay_times: float = 1.5, sample_every: int = 10, max_steps: int = 40_000,
               progress: bool = True, inputs=()) -> xr.Dataset:
    """Let a transverse wave of amplitude ``amplitude`` c_s decay in a periodic box.

    The run lasts ``decay_times`` decay times rho0 / (eta0 k^2) of the input
    viscosity, at most ``max_steps`` steps; every ``sample_every`` steps it
    records the amplitudes of sin(k y) and cos(k y) in v_x.
    """
    if not (math.isfinite(amplitude) and 0 < amplitude < 1):
        raise ParameterError(f"amplitude = {amplitude!r} is not allowed: 0 < amplitude < 1 (units of c_s)")
    if not (math.isfinite(decay_times) and decay_times > 0):
        raise ParameterError(f"decay_times = {decay_times!r} is not allowed: must be > 0")
    sample_every = positive_int("sample_every", sample_every)
    max_steps = positive_int("max_steps", max_steps, minimum=2 * sample_every)
    started, wall = now(), time.perf_counter()
    step = choose_time_step(params)
    k = 2 * math.pi / params.box_length
    decay_time = params.rho0 / (params.eta0 * k * k)
    n_records = max(2, min(max_steps, math.ceil(decay_times * decay_time / step.dt)) // sample_every)
    x, y = state["x"].values, state["y"].values
    vx = state["vx"].values - state["vx"].values.mean() + amplitude * params.c_s * np.sin(k * y)
    vx -= vx.mean()
    vy = state["vy"].values - state["vy"].values.mean()
    engine = Integrator(engine_setup(params.replace(boundary="periodic")), x, y, vx, vy)
    sin_amp, cos_amp = np.empty(n_records + 1), np.empty(n_records + 1)

    def project(i):
        sin_amp[i] = 2 * np.mean(engine.vx * np.sin(k * engine.y))
        cos_amp[i] = 2 * np.mean(engine.vx * np.cos(k * engine.y))

    project(0)
    report = Progress(n_records * sample_every, f"wave eta0={params.eta0:g}", enabled=progress)
    for i in range(1, n_records + 1):
        engine.advance(sample_every, step.dt)
        project(i)
        if not math.isfinite(sin_amp[i]):
            raise SimulationError(f"shear wave blew up at step {engine.steps} (dt = {step.dt:.3g})")
        report.update(engine.steps)
    times = np.arange(n_records + 1) * sample_every * step.dt
    ds = xr.Dataset({"amplitude_sin": ("time", sin_amp, {"units": "length time-1", "long_name":
                                                         "(2/N) sum v_x sin(k y)"}),
                     "amplitude_cos": ("time", cos_amp, {"units": "length time-1", "long_name":
                                                         "(2/N) sum v_x cos(k y)"})},
                    coords={"time": ("time", times, {"units": "time"})})
    config = {**params.as_attrs(), **step.as_attrs(), "amplitude": amplitude,
              "decay_times": decay_times, "sample_every": sample_every, "wave_number": k,
              "decay_time_input": decay_time}
    ds.attrs = {"sph_kind": "wave", **config,
                **provenance_attrs(config, inputs=inputs, started=started,
                                   wall_seconds=time.perf_counter() - wall,
                                   what="SPH shear-wave decay (periodic box)")}
    return ds
