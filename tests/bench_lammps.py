"""Speed of the engine beside LAMMPS on the same system: ``python -m tests.bench_lammps``.

LAMMPS's ``sph/taitwater/morris`` (the Lucy kernel, the Tait EOS with gamma = 7, Morris's
viscosity, the continuity density) against ours with the same model (``morris``,
``continuity``): one configuration (the lattice perturbed by 0.3 spacings, random
velocities), a periodic box, the same dt, one thread each, in this process. After a
warm-up block each, their ``--repeats`` blocks of ``--steps`` steps alternate, so that a
busy machine slows both alike. It prints a line naming the CPU, the median wall time per
step of each, and the median of the blocks' ratios. Needs the ``lammps`` extra.
"""

import argparse
import tempfile
import time
from pathlib import Path

import numpy as np

import sph
from sph.bench import machine_line
from sph.run.timestep import choose_time_step

from .test_lammps import _lammps, perturbed_configuration, write_data


def lammps_instance(lammps, data: Path, params, dt: float, steps: int):
    """A LAMMPS of ``sph/taitwater/morris`` on ``data``, warmed up by ``steps`` steps."""
    lmp = lammps.lammps(cmdargs=["-log", "none", "-screen", "none"])
    for command in ("units lj", f"dimension {params.dimension}", "boundary p p p",
                    "atom_style sph", "atom_modify map array", f"read_data {data}",
                    "pair_style sph/taitwater/morris",
                    f"pair_coeff * * {params.rho0!r} {params.c_s!r} {params.eta0!r} "
                    f"{params.h!r}",
                    f"neighbor {0.05 * params.h!r} bin", "fix integrate all sph",
                    f"timestep {dt!r}", f"run {steps}"):
        lmp.command(command)
    return lmp


def seconds_per_step(advance, steps: int) -> float:
    """Wall time [s] per step of ``advance(steps)``."""
    start = time.perf_counter()
    advance(steps)
    return (time.perf_counter() - start) / steps


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(prog="python -m tests.bench_lammps", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--dimension", type=int, choices=(2, 3), default=3)
    parser.add_argument("--n-side", type=int, default=16)
    parser.add_argument("--kappa", type=float, default=2.0)
    parser.add_argument("--mach", type=float, default=0.1)
    parser.add_argument("--eta0", type=float, default=0.1)
    parser.add_argument("--steps", type=int, default=200, help="steps per timed block")
    parser.add_argument("--repeats", type=int, default=5, help="timed blocks")
    args = parser.parse_args(argv)
    lammps = _lammps()
    params = sph.Params(dimension=args.dimension, n_side=args.n_side, kappa=args.kappa,
                        mach=args.mach, eta0=args.eta0, viscous_force="morris",
                        density="continuity", boundary="periodic")
    engine = perturbed_configuration(params, moving=True)
    dt = choose_time_step(params).dt
    engine.advance(args.steps, dt)  # compiled and warmed up
    with tempfile.TemporaryDirectory() as tmp:
        data = Path(tmp) / "config.data"
        write_data(data, engine, params)
        lmp = lammps_instance(lammps, data, params, dt, args.steps)
    try:  # the blocks interleaved, so that both see the same machine
        times = np.array([(seconds_per_step(lambda n: lmp.command(f"run {n}"), args.steps),
                           seconds_per_step(lambda n: engine.advance(n, dt), args.steps))
                          for _ in range(args.repeats)])
    finally:
        lmp.close()
    theirs, ours = np.median(times, axis=0)
    ratio = np.median(times[:, 0] / times[:, 1])
    print(machine_line())
    print(f"{args.dimension}D, N = {params.n_particles}, kappa = {args.kappa:g}, Ma {args.mach:g}, "
          f"eta0 {args.eta0:g}, dt {dt:.3g}, {engine.n_interacting} pairs inside h")
    print(f"  LAMMPS sph/taitwater/morris: {theirs * 1e6:9.1f} us/step")
    print(f"  ours (morris, continuity):   {ours * 1e6:9.1f} us/step")
    print(f"  LAMMPS / ours, the median of the blocks' ratios: {ratio:.2f}")


if __name__ == "__main__":
    main()
