"""``sph shear-to-precision``: a sheared run that stops once its viscosities are precise.

A command of its own, so that its code fingerprint (:mod:`sph.data.fingerprint`) holds
the analysis that decides where such a run stops, while that of ``sph shear`` (every
run of fixed length) does not: an edit to the analysis re-runs only runs to a precision.
"""

from ..analysis.precision import PreciseEnough
from . import default_of
from ..run.shear import shear
from .runs import run_shear, shear_parser


def register(sub) -> None:
    """Add ``shear-to-precision`` to the subparsers ``sub``."""
    s = shear_parser(sub, "shear-to-precision", "sheared run that stops once every eta's "
                     "standard error is at most --target-stderr |eta_total|",
                     "the cap: at most this many time steps")
    s.add_argument("--target-stderr", type=float, required=True,
                   help="stop once the standard error of eta_kin, eta_pot, eta_diss and "
                   "eta_total (blocking with a plateau, after the transient) is at most this "
                   "fraction of |eta_total| and the kept window is stationary")
    s.add_argument("--check-every", type=int, default=default_of(shear, "check_every"),
                   help="steps between the tests (a multiple of --sample-every; 0: every "
                   "tenth of --steps)")
    s.set_defaults(handler=_shear_to_precision)


def _shear_to_precision(args) -> None:
    run_shear(args, stop_when=PreciseEnough(args.target_stderr), check_every=args.check_every)
