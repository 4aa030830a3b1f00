"""Commands that analyse runs: ``sph analyse``, ``sph timestep-check``, ``sph summarize``,
``sph study-summary``, ``sph wave-summary``, ``sph findings``."""

import argparse
import json
from pathlib import Path

from ..analysis.findings import (absent_study, findings_html, findings_markdown, paper_findings,
                                 study_findings)
from ..analysis.point import analyse_run
from ..campaign.cost import campaign_cost, cost_csv, cost_summary
from ..campaign.summary import open_points, study_summary, summarize, wave_summary
from ..campaign.timestep_check import timestep_check, timestep_table
from ..data.contract import STUDIES
from ..data.netcdf import atomic, read_dataset, write_dataset, write_text
from ..data.provenance import provenance_attrs
from ..errors import FileContractError, ParameterError
from . import default_of


def register(sub) -> None:
    """Add the analysis commands to the subparsers ``sub``."""
    a = sub.add_parser("analyse", help="transient cut, viscosities, density and acceleration "
                       "statistics of one series file into a point file",
                       formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    a.add_argument("series", help="series file written by 'sph shear'")
    a.add_argument("--out", required=True, help="point file to write (netCDF)")
    a.add_argument("--bins", type=int, default=default_of(analyse_run, "bins"), help="bins of the a_x / sigma histogram")
    a.add_argument("--span", type=float, default=default_of(analyse_run, "span"), help="histogram range, +-span sigma")
    a.set_defaults(handler=_analyse)

    t = sub.add_parser("timestep-check", help="compare the points at dt and at dt * factor: an equivalence test per quantity, within its margin (sph.analysis.verdict.MARGINS)",
                       formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    t.add_argument("points", nargs="+", help="point files written by 'sph analyse'")
    t.add_argument("--dt-factor", type=float, required=True, help="factor of the smaller dt")
    t.add_argument("--looks", type=int, default=default_of(timestep_check, "looks"),
                   help="tests of a sequential repeat (sph shear-to-equivalence --looks): "
                   "the check uses their z")
    t.add_argument("--out", required=True, help="verdicts (netCDF)")
    t.add_argument("--csv", required=True, help="table of every comparison (CSV)")
    t.set_defaults(handler=_timestep_check)

    m = sub.add_parser("summarize", help="points and time-step verdicts into the campaign summary")
    m.add_argument("points", nargs="+", help="point files written by 'sph analyse'")
    m.add_argument("--timestep", required=True, help="verdicts written by 'sph timestep-check'")
    m.add_argument("--replicas", nargs="+", default=[], help="point files of replicas (other "
                   "seeds) of some points at the reference dt")
    m.add_argument("--config-json", default="{}", help="the campaign configuration (JSON), "
                   "recorded in the provenance")
    m.add_argument("--out", required=True, help="summary file to write (netCDF)")
    m.set_defaults(handler=_summarize)

    ws = sub.add_parser("wave-summary", help="decay fits of wave files into one summary")
    ws.add_argument("waves", nargs="+", help="wave files written by 'sph wave'")
    ws.add_argument("--out", required=True, help="summary file to write (netCDF)")
    ws.set_defaults(handler=_wave_summary)

    rs = sub.add_parser("study-summary", help="points of runs at several kappa, n_side or "
                        "SPH schemes, into one summary over it")
    rs.add_argument("points", nargs="+", help="point files written by 'sph analyse'")
    rs.add_argument("--over", required=True, choices=sorted(STUDIES),
                    help="what the runs vary: kappa (resolution study), n_side (size study) "
                    "or scheme (kernel/viscous force; scheme study)")
    rs.add_argument("--config-json", default="{}", help="the study's configuration (JSON), "
                    "recorded in the provenance")
    rs.add_argument("--out", required=True, help="summary file to write (netCDF)")
    rs.set_defaults(handler=_study_summary)

    c = sub.add_parser("cost", help="a campaign's cost from its benchmark files (CSV), with "
                       "the runs' steps from their series beside them (../shear/)")
    c.add_argument("benchmarks", help="folder of the campaign's Snakemake benchmark files")
    c.add_argument("--out", required=True, help="CSV file to write")
    c.set_defaults(handler=_cost)

    fd = sub.add_parser("findings", help="the paper's findings checked against a summary "
                        "(HTML or Markdown)")
    fd.add_argument("summary", help="summary file written by 'sph summarize'")
    fd.add_argument("--resolution", help="resolution summary (the claims about kappa)")
    fd.add_argument("--sizes", help="size summary (the claims about N)")
    fd.add_argument("--title", default="The paper's findings, checked", help="page title")
    fd.add_argument("--benchmarks", help="folder of the campaign's benchmark files: its cost "
                    "goes into the page's footer")
    fd.add_argument("--out", required=True, help="file to write: HTML, or Markdown if it ends "
                    "in .md")
    fd.set_defaults(handler=_findings)


def _config(text: str) -> dict:
    """The --config-json option as a mapping."""
    try:
        config = json.loads(text)
    except json.JSONDecodeError as err:
        raise ParameterError(f"--config-json is not valid JSON ({err})") from None
    if not isinstance(config, dict):
        raise ParameterError(f"--config-json = {text[:40]!r} is not allowed: a JSON object")
    return config


def _analyse(args) -> None:
    point = analyse_run(read_dataset(args.series, kind="series"), bins=args.bins, span=args.span)
    point.attrs.update(provenance_attrs({"bins": args.bins, "span": args.span},
                                        inputs=[args.series], what="Analysis of one SPH run"))
    write_dataset(point, args.out)


def _timestep_check(args) -> None:
    points = open_points(args.points)
    check = timestep_check(points, args.dt_factor, args.looks)
    with atomic(args.out) as out:  # both files or neither
        write_dataset(check, out)
        write_text(args.csv, timestep_table(points, check))


def _summarize(args) -> None:
    check = read_dataset(args.timestep, kind="timestep_check")
    replicas = open_points(args.replicas) if args.replicas else None
    summary = summarize(open_points(args.points), check, _config(args.config_json),
                        inputs=[*args.points, args.timestep, *args.replicas], replicas=replicas)
    write_dataset(summary, args.out)


def _wave_summary(args) -> None:
    write_dataset(wave_summary([read_dataset(p, kind="wave") for p in args.waves],
                               inputs=args.waves), args.out)


def _study_summary(args) -> None:
    write_dataset(study_summary([read_dataset(p, kind="point") for p in args.points], args.over,
                                _config(args.config_json), inputs=args.points), args.out)


def _findings(args) -> None:
    try:
        findings = paper_findings(read_dataset(args.summary, kind="summary"))
    except FileContractError as err:
        raise FileContractError(f"{args.summary}: {err}") from None
    for path, over in ((args.resolution, "kappa"), (args.sizes, "n_side")):
        findings += (study_findings(read_dataset(path, kind=STUDIES[over].kind), over) if path
                     else absent_study(over))
    footer = cost_summary(campaign_cost(_folder(args.benchmarks))) if args.benchmarks else ""
    page = findings_markdown if args.out.endswith(".md") else findings_html
    write_text(args.out, page(findings, args.title, footer))


def _folder(path: str) -> Path:
    """``path``, refused with a one-line error unless it is a folder."""
    if not Path(path).is_dir():
        raise ParameterError(f"{path} is not a folder of benchmark files")
    return Path(path)


def _cost(args) -> None:
    write_text(args.out, cost_csv(campaign_cost(_folder(args.benchmarks))))
