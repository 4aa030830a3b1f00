"""The figure command: ``sph figures``."""

from ..campaign import figures
from ..data.contract import STUDIES
from ..data.netcdf import read_dataset
from ..errors import ParameterError


#: the figures of the studies: figure -> (its option, the dimension of the study)
STUDY_FIGURES = {"kappa": ("resolution", "kappa"), "size": ("sizes", "n_side"),
                 "schemes": ("schemes", "scheme")}


def register(sub) -> None:
    """Add the figure command to the subparsers ``sub``."""
    f = sub.add_parser("figures", help="draw one of the paper's figures (PNG, PDF, ...)")
    f.add_argument("figure", choices=["fig1", "fig2", "fig3", "fig4", "wave", "profile", "rdf",
                                          "kappa", "size", "schemes"])
    f.add_argument("--waves", help="wave summary (wave; with --summary for the stress viscosity)")
    f.add_argument("--summary", help="summary file (fig1, fig2, fig3, profile, rdf)")
    f.add_argument("--resolution", help="resolution summary (kappa)")
    f.add_argument("--sizes", help="size summary (size)")
    f.add_argument("--schemes", help="scheme summary (schemes)")
    f.add_argument("--series", nargs="*", default=[], help="series files with snapshots (fig4)")
    f.add_argument("--out", nargs="+", required=True, help="files to write; format from suffix")
    f.add_argument("--title", default="", help="label printed above the figure")
    f.add_argument("--quick-look", action="store_true", help="mark the figure as a quick look")
    f.add_argument("--pdf-mach", type=float, default=3.0, help="Mach number of fig2")
    f.add_argument("--pdf-eta0", type=float, nargs="+", default=[1e-5, 1e-4, 1e-3, 1e-2],
                   help="eta0 values of fig2 (the fit is to the smallest)")
    f.set_defaults(handler=_figures)


def _figures(args) -> None:
    for path in args.out:
        suffix = path.rpartition(".")[2].lower() if "." in path else ""
        if suffix not in figures.FORMATS:
            raise ParameterError(f"--out {path}: the format is read from the suffix, one of "
                                 f"{', '.join(sorted(figures.FORMATS))}")
    style = {"title": args.title, "quick_look": args.quick_look}
    if args.figure == "wave":
        if not (args.waves and args.summary):
            raise ParameterError("the wave figure needs --waves and --summary")
        fig = figures.fig_wave(read_dataset(args.waves, kind="wave_summary"),
                               read_dataset(args.summary, kind="summary"), **style)
    elif args.figure in STUDY_FIGURES:
        option, over = STUDY_FIGURES[args.figure]
        if not getattr(args, option):
            raise ParameterError(f"the {args.figure} figure needs --{option}")
        fig = figures.fig_study(read_dataset(getattr(args, option), kind=STUDIES[over].kind),
                                over, **style)
    elif args.figure == "fig4":
        if not args.series:
            raise ParameterError("fig4 needs --series files with snapshots")
        fig = figures.fig4([read_dataset(p, kind="series") for p in args.series], **style)
    else:
        if not args.summary:
            raise ParameterError(f"{args.figure} needs --summary")
        summary = read_dataset(args.summary, kind="summary")
        if args.figure == "fig2":
            fig = figures.fig2(summary, args.pdf_mach, args.pdf_eta0, **style)
        else:
            draw = {"fig1": figures.fig1, "fig3": figures.fig3, "profile": figures.fig_profile,
                    "rdf": figures.fig_rdf}[args.figure]
            fig = draw(summary, **style)
    figures.save(fig, args.out)
