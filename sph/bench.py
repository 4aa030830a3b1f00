"""Speed benchmark of the engine: ``python -m sph.bench [--sizes 32 64 128 256]
[--dimension 3]``.

For each N = n_side^D, at kappa = 3 in 2D and 2 in 3D (docs/3d.md) unless ``--kappa``
(single thread, after JIT warm-up, in a fresh process per size and regime so that peak
memory is that case's own): a disordered configuration (lattice sites moved by up to 3
spacings, particle order shuffled as a flow would) is sheared with the engine's default
dt (the paper's in 2D), in two regimes:

- calm: Ma 0.1, eta0 = 0.1, the particles at the streaming velocity;
- kinetic: Ma 3, eta0 = 1e-5, with random peculiar velocities of rms c_s in
  each direction, as in the kinetic regime of the paper's Fig. 1, where the
  Verlet list lasts only a few steps.

After a warm-up it runs ``--repeats`` blocks of steps and prints the median wall
time per step, particle-steps per second, pairs per step (inside h, and in the
Verlet list), steps per list rebuild, and peak resident memory, after a line
naming the CPU, what numba compiled for, and the commit.
"""

import argparse
import json
import resource
import subprocess
import sys
import time

import numpy as np


#: (mach, eta0, rms peculiar velocity / c_s) of each regime
REGIMES = {"calm": (0.1, 0.1, 0.0), "kinetic": (3.0, 1e-5, 1.0)}


#: n_side of each size, and kappa = h/dx, by dimension
SIZES = {2: [32, 64, 128, 256], 3: [12, 16, 24]}
KAPPA = {2: 3.0, 3: 2.0}


def measure(n_side: int, regime: str, repeats: int, particle_steps: float,
            dimension: int = 2, kappa: float | None = None) -> dict:
    """One size in one regime, in this process."""
    from .engine.box import streaming_velocity
    from .engine.integrate import Integrator
    from .run.engine_setup import engine_setup
    from .run.lattice import perturbed_lattice
    from .run.params import Params
    from .run.timestep import choose_time_step

    mach, eta0, thermal = REGIMES[regime]
    p = Params(dimension=dimension, n_side=n_side, mach=mach, eta0=eta0,
               kappa=KAPPA[dimension] if kappa is None else kappa)
    dt = choose_time_step(p).dt
    rng = np.random.default_rng(1)
    positions = perturbed_lattice(p, 3.0, rng)
    order = rng.permutation(p.n_particles)
    positions = tuple(c[order] for c in positions)
    peculiar = thermal * p.c_s * rng.standard_normal((dimension, p.n_particles))
    streaming = streaming_velocity(positions[1], p.shear_rate, p.box_length)
    engine = Integrator.of(engine_setup(p), positions, (streaming + peculiar[0], *peculiar[1:]))
    steps = max(10, int(particle_steps / p.n_particles))
    engine.advance(steps, dt)  # warm-up: compile, settle the start-up
    rebuilds = engine.rebuilds
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        engine.advance(steps, dt)
        times.append((time.perf_counter() - start) / steps)
    step = float(np.median(times))
    engine.measure()
    return {"regime": regime, "n_side": n_side, "N": p.n_particles, "kappa": p.kappa,
            "seconds_per_step": step, "particle_steps_per_s": p.n_particles / step,
            "pairs_in_support": engine.n_interacting, "pairs_listed": engine.n_pairs,
            "steps_per_rebuild": repeats * steps / max(engine.rebuilds - rebuilds, 1),
            "peak_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
            "spread": float((max(times) - min(times)) / step)}


def machine_line() -> str:
    """The first line of a benchmark: the CPU, what numba compiles for, and the commit."""
    from .data.provenance import git_state, machine
    cpu = machine()
    commit, dirty = git_state()
    return (f"machine: {cpu['cpu_model']} (compiled for {cpu['llvm_cpu']}: "
            f"{cpu['cpu_vector_extensions']}); commit {commit}{' dirty' if dirty == 1 else ''}")


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m sph.bench", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--dimension", type=int, choices=(2, 3), default=2,
                        help="2 (the paper's) or 3 (docs/3d.md)")
    parser.add_argument("--sizes", type=int, nargs="+", default=None,
                        help="n_side values, N = n_side^D (default: 32 64 128 256 in 2D, "
                        "12 16 24 in 3D)")
    parser.add_argument("--kappa", type=float, default=None,
                        help="h/dx (default: 3 in 2D, 2 in 3D)")
    parser.add_argument("--regimes", nargs="+", choices=sorted(REGIMES), default=["calm", "kinetic"],
                        help="flow regimes to time (default: both)")
    parser.add_argument("--repeats", type=int, default=7, help="timed blocks per size")
    parser.add_argument("--particle-steps", type=float, default=2e6,
                        help="particle-steps per timed block")
    parser.add_argument("--one", nargs=2, help=argparse.SUPPRESS)  # a child: n_side regime
    args = parser.parse_args(argv)
    sizes = SIZES[args.dimension] if args.sizes is None else args.sizes
    kappa = KAPPA[args.dimension] if args.kappa is None else args.kappa
    if args.one:
        print(json.dumps(measure(int(args.one[0]), args.one[1], args.repeats, args.particle_steps,
                                 args.dimension, kappa)))
        return 0
    import os

    env = {**os.environ, "NUMBA_NUM_THREADS": "1"}
    print(machine_line())
    print(f"{args.dimension}D, kappa = {kappa:g}, one thread")
    print(f"{'regime':>8} {'N':>7} {'us/step':>10} {'Mp-steps/s':>11} {'ns/particle-step':>17} "
          f"{'pairs<h':>9} {'listed':>9} {'steps/rebuild':>13} {'peak MB':>8} {'spread':>7}")
    rows = []
    for n_side in sizes:
        for regime in args.regimes:
            out = subprocess.run([sys.executable, "-m", "sph.bench", "--one", str(n_side), regime,
                                  "--repeats", str(args.repeats), "--particle-steps",
                                  str(args.particle_steps), "--dimension", str(args.dimension),
                                  "--kappa", str(kappa)],
                                 capture_output=True, text=True, env=env, check=True)
            r = json.loads(out.stdout.strip().splitlines()[-1])
            rows.append(r)
            print(f"{r['regime']:>8} {r['N']:>7} {r['seconds_per_step'] * 1e6:>10.1f} "
                  f"{r['particle_steps_per_s'] / 1e6:>11.2f} "
                  f"{1e9 / r['particle_steps_per_s']:>17.1f} {r['pairs_in_support']:>9} "
                  f"{r['pairs_listed']:>9} {r['steps_per_rebuild']:>13.1f} "
                  f"{r['peak_rss_mb']:>8.0f} {r['spread']:>7.2f}", flush=True)
    for regime in args.regimes:
        cost = [1 / r["particle_steps_per_s"] for r in rows if r["regime"] == regime]
        print(f"{regime}: cost per particle-step, largest/smallest over sizes: "
              f"{max(cost) / min(cost):.2f}")
    for n_side in sizes:
        step = {r["regime"]: r["seconds_per_step"] for r in rows if r["n_side"] == n_side}
        if len(step) == len(REGIMES):
            print(f"N = {n_side ** args.dimension}: kinetic / calm cost per step {step['kinetic'] / step['calm']:.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
