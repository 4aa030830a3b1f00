"""Command line: ``sph relax``, ``sph shear``, ``sph info`` (also ``python -m sph``)."""

import argparse
import json
import sys

from .io import FileContractError, read_dataset, write_dataset
from .params import ParameterError, Params
from .simulate import RelaxationError, SimulationError, relax, shear, state_params

_DEFAULTS = Params()


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="sph", description="2D SPH (Lucy kernel) under Lees-Edwards shear: implicit "
        "atomistic viscosities after Ellero, Espanol & Adams, PRE 82, 046702 (2010). "
        "Units: box length L, density rho0 and shear rate set the scales.")
    sub = parser.add_subparsers(dest="command", required=True)

    r = sub.add_parser("relax", help="relax a perturbed lattice (no shear) into a state file",
                       formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    r.add_argument("--mach", type=float, required=True,
                   help="Mach number Ma = shear_rate L / c_s (paper: 0.1 and 3)")
    r.add_argument("--out", required=True, help="state file to write (netCDF)")
    r.add_argument("--n-side", type=int, default=_DEFAULTS.n_side,
                   help="particles per side; N = n_side^2")
    r.add_argument("--kappa", type=float, default=_DEFAULTS.kappa,
                   help="kernel support over lattice spacing, h = kappa L / n_side")
    r.add_argument("--gamma", type=float, default=_DEFAULTS.gamma, help="EOS exponent (Eq. 6)")
    r.add_argument("--seed", type=int, default=_DEFAULTS.seed, help="seed of the perturbation")
    r.add_argument("--rho0", type=float, default=_DEFAULTS.rho0, help="reference density [mass/length^2]")
    r.add_argument("--box-length", type=float, default=_DEFAULTS.box_length, help="L [length]")
    r.add_argument("--shear-rate", type=float, default=_DEFAULTS.shear_rate,
                   help="shear rate of the later production run [1/time]; sets c_s with Ma")
    r.add_argument("--skin", type=float, default=_DEFAULTS.skin, help="Verlet skin [fraction of h]")
    r.add_argument("--relax-eta0", type=float, default=0.1,
                   help="viscosity of the relaxation [mass/(length time)]")
    r.add_argument("--displacement", type=float, default=3.0,
                   help="initial random displacement of the lattice sites [spacings]")
    r.add_argument("--order-tol", type=float, default=10.0,
                   help="disordered when lattice order S < order_tol / N")
    r.add_argument("--calm-tol", type=float, default=1e-3, help="calm when v_rms < calm_tol c_s")
    r.add_argument("--max-steps", type=int, default=200_000,
                   help="step cap; the run fails if not relaxed by then")
    r.add_argument("--quiet", action="store_true", help="no progress on stderr")

    s = sub.add_parser("shear", help="sheared production run from a state file",
                       formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    s.add_argument("state", help="state file written by 'sph relax'")
    s.add_argument("--eta0", type=float, required=True,
                   help="input shear viscosity eta0 [mass/(length time)]")
    s.add_argument("--steps", type=int, required=True, help="number of time steps")
    s.add_argument("--out", required=True, help="series file to write (netCDF)")
    s.add_argument("--dt", type=float, default=None,
                   help="time step [time]; default: the paper's, checked against the sound "
                   "and viscous limits")
    s.add_argument("--dt-factor", type=float, default=1.0,
                   help="multiply the chosen dt by this (0.5 for the time-step check)")
    s.add_argument("--sample-every", type=int, default=100,
                   help="steps per record; each record is the mean over those steps")
    s.add_argument("--accel-every", type=int, default=1000,
                   help="steps between samples of a_x of all particles (0: none)")
    s.add_argument("--snapshot-every", type=int, default=0,
                   help="steps between field snapshots (0: none)")
    s.add_argument("--skin", type=float, default=None, help="Verlet skin [fraction of h]; "
                   "default: the state's")
    s.add_argument("--quiet", action="store_true", help="no progress on stderr")

    i = sub.add_parser("info", help="print the parameters and provenance of a file")
    i.add_argument("file", help="state, series or summary file")
    i.add_argument("--json", action="store_true", help="attributes as JSON")
    return parser


def _relax(args) -> None:
    params = Params(n_side=args.n_side, kappa=args.kappa, mach=args.mach, gamma=args.gamma,
                    seed=args.seed, rho0=args.rho0, box_length=args.box_length,
                    shear_rate=args.shear_rate, skin=args.skin)
    state = relax(params, eta0=args.relax_eta0, displacement=args.displacement,
                  order_tol=args.order_tol, calm_tol=args.calm_tol, max_steps=args.max_steps,
                  progress=not args.quiet)
    write_dataset(state, args.out)


def _shear(args) -> None:
    state = read_dataset(args.state, kind="state")
    changes = {"eta0": args.eta0, "dt": args.dt}
    if args.skin is not None:
        changes["skin"] = args.skin
    params = state_params(state, **changes)
    series = shear(state, params, steps=args.steps, sample_every=args.sample_every,
                   accel_every=args.accel_every, snapshot_every=args.snapshot_every,
                   dt_factor=args.dt_factor, progress=not args.quiet, inputs=[args.state])
    write_dataset(series, args.out)


def _info(args) -> None:
    ds = read_dataset(args.file)
    attrs = {k: (v.item() if hasattr(v, "item") else v) for k, v in ds.attrs.items()}
    if args.json:
        print(json.dumps(attrs, indent=1, sort_keys=True, default=str))
        return
    print(f"{args.file}: {attrs.get('sph_kind', 'unknown kind')}")
    for key, value in attrs.items():
        if key != "config_json":
            print(f"  {key} = {value}")
    print("variables:")
    for name, var in ds.data_vars.items():
        print(f"  {name}{tuple(var.dims)} [{var.attrs.get('units', '')}]")


def main(argv=None) -> int:
    args = _parser().parse_args(argv)
    try:
        {"relax": _relax, "shear": _shear, "info": _info}[args.command](args)
    except (ParameterError, FileContractError) as err:
        print(f"sph {args.command}: error: {err}", file=sys.stderr)
        return 2
    except (RelaxationError, SimulationError) as err:
        print(f"sph {args.command}: failed: {err}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
