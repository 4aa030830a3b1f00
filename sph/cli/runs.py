"""Commands that run the engine: ``sph relax``, ``sph shear``, ``sph wave``."""

import argparse
import math
import os
import sys

from ..data.netcdf import read_dataset, write_dataset
from . import default_of
from ..errors import SimulationError
from ..run.checkpoint import Checkpointer
from ..run.params import CHOICES, ParameterError, Params, field_type
from ..run.relax import relax, state_params
from ..run.shear import shear
from ..run.wave import shear_wave

_DEFAULTS = Params()
#: the Params fields that ``sph relax`` takes as options (of their type, with their
#: defaults), beside --mach, and what each means
_RELAX_FIELDS = {
    "dimension": "2 (the paper's) or 3: a cubic box, flow along x, gradient along y, z "
                 "periodic",
    "n_side": "particles per side; N = n_side^D",
    "kappa": "kernel support over lattice spacing, h = kappa L / n_side",
    "kernel": f"smoothing kernel of support h: {', '.join(CHOICES['kernel'])}",
    "viscous_force": f"dissipative pair force: {', '.join(CHOICES['viscous_force'])} (the "
                     "paper's Eq. 5)",
    "density": f"density: {', '.join(CHOICES['density'])} (the paper's Eq. 1)",
    "gamma": "EOS exponent (Eq. 6)",
    "seed": "seed of the perturbation",
    "rho0": "reference density [mass/length^D]",
    "box_length": "L [length]",
    "shear_rate": "shear rate of the later production run [1/time]; sets c_s with Ma",
    "skin": "Verlet skin [fraction of h]",
}


def register(sub) -> None:
    """Add the run commands to the subparsers ``sub``."""
    r = sub.add_parser("relax", help="relax a perturbed lattice (no shear) into a state file",
                       formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    r.add_argument("--mach", type=float, required=True,
                   help="Mach number Ma = shear_rate L / c_s (paper: 0.1 and 3)")
    r.add_argument("--out", required=True, help="state file to write (netCDF)")
    for name, about in _RELAX_FIELDS.items():
        flag = f"--{name.replace('_', '-')}"
        flags = ("--dim", flag) if name == "dimension" else (flag,)
        r.add_argument(*flags, dest=name, type=field_type(name), default=getattr(_DEFAULTS, name),
                       help=about)
    _keyword_options(r, relax, (
        ("--relax-eta0", float, "viscosity of the relaxation [mass/(length time)]", "eta0"),
        ("--displacement", float, "initial random displacement of the lattice sites [spacings]"),
        ("--order-tol", float, "disordered when lattice order S < order_tol / N"),
        ("--calm-tol", float, "calm when v_rms < calm_tol c_s"),
        ("--max-steps", int, "step cap; the run fails if not relaxed by then")))
    r.add_argument("--quiet", action="store_true", help="no progress on stderr")
    _checkpoint_options(r)
    r.set_defaults(handler=_relax)

    s = shear_parser(sub, "shear", "sheared production run from a state file",
                     "number of time steps")
    s.set_defaults(handler=run_shear)

    w = _from_state(sub, "wave", "shear-wave decay in a periodic box from a state file", "wave")
    _keyword_options(w, shear_wave, (
        ("--amplitude", float, "initial amplitude [c_s]"),
        ("--decay-times", float, "run length in decay times rho0 / (eta0 k^2)"),
        ("--max-steps", int, "step cap"),
        ("--sample-every", int, "steps per amplitude record")))
    w.add_argument("--quiet", action="store_true", help="no progress on stderr")
    w.set_defaults(handler=_wave)


def shear_parser(sub, name: str, about: str, steps_help: str):
    """The parser of a sheared run from a state file (``sph shear`` and the commands that
    run one their own way), with ``--steps`` meaning ``steps_help``."""
    s = _from_state(sub, name, about, "series")
    s.add_argument("--steps", type=int, required=True, help=steps_help)
    s.add_argument("--dt", type=float, default=None,
                   help="time step [time]; default: the paper's, checked against the sound "
                   "and viscous limits")
    _keyword_options(s, shear, (
        ("--dt-factor", float, "multiply the chosen dt by this (0.5 for the time-step check)"),
        ("--sample-every", int, "steps per record; each record is the mean over those steps"),
        ("--stress-every", int, "the stress is summed at every this many steps (a divisor of "
         "--sample-every), and at every step while the flow is kinetic"),
        ("--accel-every", int, "steps between samples of a_x and c_x of all particles (0: none)"),
        ("--snapshot-every", int, "steps between field snapshots (0: none)")))
    s.add_argument("--skin", type=float, default=None, help="Verlet skin [fraction of h]; "
                   "default: the state's")
    s.add_argument("--continue-from", metavar="SERIES", default=None,
                   help="start where this series of the same model ended (as the time-step "
                   "check's run at a smaller dt does); from the state if that run failed")
    s.add_argument("--on-failure", choices=["stop", "record"], default="stop",
                   help="a run that blows up: 'stop' exits 1 and keeps the partial series in "
                   "OUT.failed.nc; 'record' writes it to OUT, marked status = failed, and exits "
                   "0, so that a campaign goes on and marks the point failed")
    s.add_argument("--quiet", action="store_true", help="no progress on stderr")
    _checkpoint_options(s)
    return s


def _keyword_options(parser, function, options) -> None:
    """Options (flag, type, help[, keyword]) whose defaults are those of ``function``'s
    keywords (the keyword is the flag's name with underscores unless given)."""
    for flag, kind, about, *keyword in options:
        name = keyword[0] if keyword else flag.lstrip("-").replace("-", "_")
        parser.add_argument(flag, type=kind, default=default_of(function, name), help=about)


def _from_state(sub, name: str, about: str, kind: str):
    """A run command that starts from a state file at a given eta0 and writes OUT."""
    parser = sub.add_parser(name, help=about,
                            formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    parser.add_argument("state", help="state file written by 'sph relax'")
    parser.add_argument("--eta0", type=float, required=True,
                        help="input shear viscosity eta0 [mass/(length time)]")
    parser.add_argument("--out", required=True, help=f"{kind} file to write (netCDF)")
    return parser


def _checkpoint_options(parser) -> None:
    group = parser.add_argument_group(
        "checkpoints", "the run saves itself periodically and on SIGTERM/SIGINT (then exits "
        "128 + signal); the same command again resumes it bit for bit")
    group.add_argument("--checkpoint", default=None,
                       help="checkpoint file (default: OUT.checkpoint; removed when done)")
    group.add_argument("--checkpoint-every", type=int, default=0,
                       help="steps between checkpoints (0: by time only)")
    group.add_argument("--checkpoint-minutes", type=float, default=None,
                       help="minutes between checkpoints (0: by steps only); default from "
                       "the environment variable SPH_CHECKPOINT_MINUTES, else 10")
    group.add_argument("--no-checkpoint", action="store_true", help="no checkpoints, no resume")


#: the shortest time between checkpoints [minutes] (0.06 s; the tests use 0.005)
MIN_CHECKPOINT_MINUTES = 0.001


def _checkpoint_minutes(args) -> float:
    """--checkpoint-minutes, else SPH_CHECKPOINT_MINUTES, else 10: a finite number >= 0."""
    if args.checkpoint_minutes is not None:
        where, value = "--checkpoint-minutes", args.checkpoint_minutes
    else:
        where, value = "SPH_CHECKPOINT_MINUTES", os.environ.get("SPH_CHECKPOINT_MINUTES", "10")
    try:
        minutes = float(value)
    except ValueError:
        minutes = math.nan
    if not (math.isfinite(minutes) and (minutes == 0 or minutes >= MIN_CHECKPOINT_MINUTES)):
        raise ParameterError(f"{where} = {value!r} is not allowed: a number of minutes, 0 "
                             f"(checkpoints by steps only) or at least {MIN_CHECKPOINT_MINUTES:g} "
                             "(a checkpoint at every block would slow the run tenfold)")
    return minutes


def _checkpointer(args) -> Checkpointer:
    if args.no_checkpoint:
        return Checkpointer()
    minutes = _checkpoint_minutes(args)
    if args.checkpoint_every < 0:
        raise ParameterError(f"--checkpoint-every = {args.checkpoint_every} is not allowed: "
                             "a number of steps >= 0 (0: checkpoints by time only)")
    return Checkpointer(args.checkpoint or f"{args.out}.checkpoint",
                        every_steps=args.checkpoint_every, every_seconds=60.0 * minutes)


def _relax(args) -> None:
    params = Params(mach=args.mach, **{name: getattr(args, name) for name in _RELAX_FIELDS})
    state = relax(params, eta0=args.relax_eta0, displacement=args.displacement,
                  order_tol=args.order_tol, calm_tol=args.calm_tol, max_steps=args.max_steps,
                  progress=not args.quiet, checkpoint=(checkpoint := _checkpointer(args)))
    write_dataset(state, args.out)
    checkpoint.remove()


def run_shear(args, stop_when=None, check_every: int = 0, inputs=()) -> None:
    """``sph shear``: the run, written to ``args.out`` (``stop_when`` and ``check_every``:
    see :func:`sph.run.shear.shear`; ``inputs``: other files the run reads, for its
    provenance)."""
    state = read_dataset(args.state, kind="state")
    changes = {"eta0": args.eta0, "dt": args.dt}
    if args.skin is not None:
        changes["skin"] = args.skin
    params = state_params(state, **changes)
    earlier = None if args.continue_from is None else read_dataset(args.continue_from, kind="series")
    checkpoint = _checkpointer(args)
    try:
        series = shear(state, params, steps=args.steps, sample_every=args.sample_every,
                       stress_every=args.stress_every, accel_every=args.accel_every,
                       snapshot_every=args.snapshot_every, dt_factor=args.dt_factor,
                       continue_from=earlier, stop_when=stop_when, check_every=check_every,
                       progress=not args.quiet,
                       inputs=[args.state, *([args.continue_from] if earlier is not None else []),
                               *inputs],
                       checkpoint=checkpoint)
    except SimulationError as err:
        if args.on_failure != "record" or err.partial is None:
            raise
        write_dataset(err.partial, args.out)
        checkpoint.remove()
        print(f"sph {args.command}: failed: {err}\nsph {args.command}: the partial series, "
              f"marked status = failed, is in {args.out}", file=sys.stderr)
        return
    write_dataset(series, args.out)
    checkpoint.remove()
    if not series.attrs["dt_within_run_limits"]:
        print(f"sph {args.command}: warning: dt = {series.attrs['dt']:.4g} exceeded the "
              f"stability limits the run met (flow {series.attrs['dt_limit_flow_min']:.3g}, force "
              f"{series.attrs['dt_limit_force_min']:.3g}, friction "
              f"{series.attrs['dt_limit_friction_min']:.3g}): {args.out} is marked "
              "dt_within_run_limits = 0 and its points are not to be trusted", file=sys.stderr)


def _wave(args) -> None:
    state = read_dataset(args.state, kind="state")
    wave = shear_wave(state, state_params(state, eta0=args.eta0), amplitude=args.amplitude,
                      decay_times=args.decay_times, max_steps=args.max_steps,
                      sample_every=args.sample_every, progress=not args.quiet,
                      inputs=[args.state])
    write_dataset(wave, args.out)
