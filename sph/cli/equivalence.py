"""``sph shear-to-equivalence``: the time-step check's repeat at a smaller dt, which stops
once its check against the run at dt is decided (:mod:`sph.campaign.sequential`).

A command of its own, so that its code fingerprint (:mod:`sph.data.fingerprint`) holds
the analysis and the check that decide where such a run stops, while that of ``sph
shear`` (every run of fixed length) does not.
"""

from ..campaign.sequential import FUTILITY, EquivalentTo, looks_schedule
from ..data.netcdf import read_dataset
from ..errors import positive_int
from .runs import run_shear, shear_parser

#: looks of a repeat by default: its steps over this between the tests
LOOKS = 10


def register(sub) -> None:
    """Add ``shear-to-equivalence`` to the subparsers ``sub``."""
    s = shear_parser(sub, "shear-to-equivalence", "the time-step check's repeat: a sheared "
                     "run at --dt-factor that stops once every quantity the findings read "
                     "and the run at dt can carry is decided against that run (equivalent or "
                     "different within its margin)",
                     "the cap: at most this many time steps")
    s.add_argument("--reference", required=True, metavar="POINT",
                   help="point file of the run at dt ('sph analyse') to check against")
    s.add_argument("--looks", type=int, default=LOOKS,
                   help="at most this many tests, every --steps / --looks steps; each at the "
                   "z that keeps a false 'equivalent' at any of them at 2.3%% (Bonferroni)")
    s.add_argument("--min-steps", type=int, default=None,
                   help="no test before this many steps (the repeat's own transient and "
                   "plateau); default: a fifth of --steps")
    s.add_argument("--futility", type=float, default=FUTILITY,
                   help="stop waiting for a quantity whose chance of being decided by the cap "
                   "(averaged over what its true difference may be, given the repeat so far) "
                   "is below this at two looks in a row (default %(default)s; 0 waits to "
                   "the cap)")
    s.set_defaults(handler=_shear_to_equivalence)


def _shear_to_equivalence(args) -> None:
    steps = positive_int("steps", args.steps)
    rule = EquivalentTo(read_dataset(args.reference, kind="point"), args.looks,
                        steps // 5 if args.min_steps is None else args.min_steps, steps,
                        args.futility)
    state = read_dataset(args.state, kind="state")
    rule.check_against({**state.attrs, "eta0": args.eta0})
    run_shear(args, stop_when=rule, check_every=looks_schedule(steps, args.sample_every,
                                                              args.looks),
              inputs=[args.reference])
