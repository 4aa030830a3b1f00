"""What summing the stress at every K-th step costs in precision and saves in time:
``python -m tests.bench_stress_every RESULTS [--steps 100000] [--points 0.1:1e-05 3:1e-04]``.

For each point (Mach:eta0) of a finished campaign's RESULTS folder (``results/paper``), the
engine continues from the end of that point's run at dt, one step at a time, and keeps
every step's P_xy parts. Cut into records of 100 steps, the mean of every K-th step's
stress (K = 2, 5, 10, 20) is set beside the mean of every step's: it prints the blocking
standard error of the difference of the two, over that of the every-step mean. The square
of that ratio is about the relative growth of the variance of a run's mean at K, so 0.1
means errors 0.5% wider. It prints last the median wall time of a step summed at every
step and at every 10th (blocks of 2,000 steps alternating, in this process) at the state
of ``--time-at`` (Ma 0.1, eta0 = 0.01), after a line naming the CPU.
"""

import argparse
import time
from pathlib import Path

import numpy as np
import xarray as xr

import sph
from sph.analysis.statistics import block_average
from sph.bench import machine_line
from sph.engine.integrate import Integrator
from sph.engine.stress import observables
from sph.run.engine_setup import engine_setup
from sph.run.timestep import choose_time_step

PARTS = ("kin", "pot", "diss")
INTERVALS = (2, 5, 10, 20)
RECORD = 100


def continued_engine(results: Path, mach: str, eta0: str):
    """(params, dt, engine) at the end of the default model's run at dt of that point."""
    model = results / "shear/lucy/espanol-revenga/summation/n32/kappa3"
    series = sph.read_dataset(model / f"ma{mach}/eta{eta0}/dt1_seed1.nc", kind="series")
    state = sph.read_dataset(results / f"relax/lucy/espanol-revenga/summation/n32/kappa3/"
                             f"ma{mach}_seed1.nc", kind="state")
    params = sph.state_params(state, eta0=float(eta0))
    engine = Integrator.of(engine_setup(params), [series[f"final_{a}"].values for a in "xy"],
                           [series[f"final_v{a}"].values for a in "xy"],
                           time=float(series.attrs["final_time"]))
    return params, choose_time_step(params).dt, engine


def per_step_stress(params, dt, engine, steps: int) -> np.ndarray:
    """(steps, 3): P_xy_kin, P_xy_pot, P_xy_diss of every step."""
    out = np.empty((steps, len(PARTS)))
    for s in range(steps):
        values = observables(engine.advance(1, dt), params.mass, params.volume,
                             params.n_particles, params.dimension)
        out[s] = [values[f"P_xy_{p}"] for p in PARTS]
    return out


def error_growth(stress: np.ndarray) -> dict:
    """{(part, K): stderr of (mean of every K-th step - mean of every step) / stderr of the
    every-step mean}, over records of RECORD steps."""
    n = stress.shape[0] // RECORD * RECORD
    ratios = {}
    for c, part in enumerate(PARTS):
        every = stress[:n, c].reshape(-1, RECORD).mean(axis=1)
        for k in INTERVALS:
            sampled = stress[k - 1:n:k, c].reshape(-1, RECORD // k).mean(axis=1)
            ratios[part, k] = (block_average(sampled - every).stderr
                               / block_average(every).stderr)
    return ratios


def step_times(params, dt, engine, repeats: int = 7, block: int = 2000) -> dict:
    """Median seconds a step summed at every step (1) and at every 10th (10)."""
    times = {1: [], 10: []}
    engine.advance(block, dt)
    for _ in range(repeats):
        for k in times:
            start = time.perf_counter()
            engine.advance(block, dt, k)
            times[k].append((time.perf_counter() - start) / block)
    return {k: float(np.median(v)) for k, v in times.items()}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("results", type=Path, help="a finished campaign's results folder")
    parser.add_argument("--steps", type=int, default=100_000, help="steps at each point")
    parser.add_argument("--points", nargs="+", default=[
        "0.1:1e-05", "0.1:0.0001", "0.1:0.001", "0.1:0.01", "0.1:1", "3:0.0001", "3:0.0002",
        "3:0.0003", "3:0.001", "3:0.01"], help="points as Mach:eta0, as the file names write them")
    parser.add_argument("--time-at", default="0.1:0.01", help="the point whose step is timed")
    args = parser.parse_args()
    print(machine_line())
    print("point          kinetic  " + "  ".join(f"{p}@K={k}" for p in PARTS for k in INTERVALS))
    for point in args.points:
        mach, eta0 = point.split(":")
        params, dt, engine = continued_engine(args.results, mach, eta0)
        ratios = error_growth(per_step_stress(params, dt, engine, args.steps))
        print(f"Ma {mach:>3} {eta0:>7}  {int(engine.kinetic):>3}     "
              + "  ".join(f"{ratios[p, k]:9.3f}" for p in PARTS for k in INTERVALS))
    mach, eta0 = args.time_at.split(":")
    times = step_times(*continued_engine(args.results, mach, eta0))
    print(f"step at Ma {mach}, eta0 = {eta0}: every step {times[1] * 1e6:.1f} us, every 10th "
          f"{times[10] * 1e6:.1f} us, ratio {times[10] / times[1]:.3f}")


if __name__ == "__main__":
    main()
