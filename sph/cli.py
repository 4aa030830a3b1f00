"""Command line (also ``python -m sph``).

Runs: ``sph relax``, ``sph shear``. Campaign analysis: ``sph analyse`` (one
series -> one point file), ``sph timestep-check``, ``sph summarize`` (points ->
summary), ``sph resolution-summary`` (points at several kappa), ``sph figures``.
Validation: ``sph wave``, ``sph wave-summary``, ``sph findings``. Any file: ``sph info``.
"""

import argparse
import json
import os
import sys

from .checkpoint import Checkpointer, RunInterrupted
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
    _checkpoint_options(r)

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
    s.add_argument("--on-failure", choices=["stop", "record"], default="stop",
                   help="a run that blows up: 'stop' exits 1 and keeps the partial series in "
                   "OUT.failed.nc; 'record' writes it to OUT, marked status = failed, and exits "
                   "0, so that a campaign goes on and marks the point failed")
    s.add_argument("--quiet", action="store_true", help="no progress on stderr")
    _checkpoint_options(s)

    a = sub.add_parser("analyse", help="transient cut, viscosities, density and acceleration "
                       "statistics of one series file into a point file",
                       formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    a.add_argument("series", help="series file written by 'sph shear'")
    a.add_argument("--out", required=True, help="point file to write (netCDF)")
    a.add_argument("--bins", type=int, default=81, help="bins of the a_x / sigma histogram")
    a.add_argument("--span", type=float, default=10.0, help="histogram range, +-span sigma")

    t = sub.add_parser("timestep-check", help="compare the points at dt and at dt * factor",
                       formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    t.add_argument("points", nargs="+", help="point files written by 'sph analyse'")
    t.add_argument("--dt-factor", type=float, required=True, help="factor of the smaller dt")
    t.add_argument("--n-sigma", type=float, default=2.0,
                   help="pass if |difference| <= n_sigma * combined standard error")
    t.add_argument("--out", required=True, help="verdicts (netCDF)")
    t.add_argument("--csv", required=True, help="table of every comparison (CSV)")

    m = sub.add_parser("summarize", help="points and time-step verdicts into the campaign summary")
    m.add_argument("points", nargs="+", help="point files written by 'sph analyse'")
    m.add_argument("--timestep", required=True, help="verdicts written by 'sph timestep-check'")
    m.add_argument("--config-json", default="{}", help="the campaign configuration (JSON), "
                   "recorded in the provenance")
    m.add_argument("--out", required=True, help="summary file to write (netCDF)")

    f = sub.add_parser("figures", help="draw one of the paper's figures (PNG, PDF, ...)")
    f.add_argument("figure", choices=["fig1", "fig2", "fig3", "fig4", "wave", "profile", "kappa"])
    f.add_argument("--waves", help="wave summary (wave; with --summary for the stress viscosity)")
    f.add_argument("--summary", help="summary file (fig1, fig2, fig3, profile)")
    f.add_argument("--resolution", help="resolution summary (kappa)")
    f.add_argument("--series", nargs="*", default=[], help="series files with snapshots (fig4)")
    f.add_argument("--out", nargs="+", required=True, help="files to write; format from suffix")
    f.add_argument("--title", default="", help="label printed above the figure")
    f.add_argument("--quick-look", action="store_true", help="mark the figure as a quick look")
    f.add_argument("--pdf-mach", type=float, default=3.0, help="Mach number of fig2")
    f.add_argument("--pdf-eta0", type=float, nargs="+", default=[1e-5, 1e-4, 1e-3, 1e-2],
                   help="eta0 values of fig2 (the fit is to the smallest)")

    w = sub.add_parser("wave", help="shear-wave decay in a periodic box from a state file",
                       formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    w.add_argument("state", help="state file written by 'sph relax'")
    w.add_argument("--eta0", type=float, required=True,
                   help="input shear viscosity eta0 [mass/(length time)]")
    w.add_argument("--out", required=True, help="wave file to write (netCDF)")
    w.add_argument("--amplitude", type=float, default=0.01, help="initial amplitude [c_s]")
    w.add_argument("--decay-times", type=float, default=1.5,
                   help="run length in decay times rho0 / (eta0 k^2)")
    w.add_argument("--max-steps", type=int, default=40000, help="step cap")
    w.add_argument("--sample-every", type=int, default=10, help="steps per amplitude record")
    w.add_argument("--quiet", action="store_true", help="no progress on stderr")

    ws = sub.add_parser("wave-summary", help="decay fits of wave files into one summary")
    ws.add_argument("waves", nargs="+", help="wave files written by 'sph wave'")
    ws.add_argument("--out", required=True, help="summary file to write (netCDF)")

    rs = sub.add_parser("resolution-summary",
                        help="points of runs at several kappa into one summary over kappa")
    rs.add_argument("points", nargs="+", help="point files written by 'sph analyse'")
    rs.add_argument("--config-json", default="{}", help="the study's configuration (JSON), "
                    "recorded in the provenance")
    rs.add_argument("--out", required=True, help="summary file to write (netCDF)")

    fd = sub.add_parser("findings", help="the paper's findings checked against a summary (HTML)")
    fd.add_argument("summary", help="summary file written by 'sph summarize'")
    fd.add_argument("--resolution", help="resolution summary (the claims about kappa)")
    fd.add_argument("--title", default="The paper's findings, checked", help="page title")
    fd.add_argument("--out", required=True, help="HTML file to write")

    i = sub.add_parser("info", help="print the parameters and provenance of a file")
    i.add_argument("file", help="state, series or summary file")
    i.add_argument("--json", action="store_true", help="attributes as JSON")
    return parser


def _checkpoint_options(parser) -> None:
    group = parser.add_argument_group(
        "checkpoints", "the run saves itself periodically and on SIGTERM/SIGINT (then exits "
        "128 + signal); the same command again resumes it bit for bit")
    group.add_argument("--checkpoint", default=None,
                       help="checkpoint file (default: OUT.checkpoint; removed when done)")
    group.add_argument("--checkpoint-every", type=int, default=0,
                       help="steps between checkpoints (0: by time only)")
    group.add_argument("--checkpoint-minutes", type=float,
                       default=float(os.environ.get("SPH_CHECKPOINT_MINUTES", 10.0)),
                       help="minutes between checkpoints (0: by steps only); default from "
                       "the environment variable SPH_CHECKPOINT_MINUTES, else 10")
    group.add_argument("--no-checkpoint", action="store_true", help="no checkpoints, no resume")


def _checkpointer(args) -> Checkpointer:
    if args.no_checkpoint:
        return Checkpointer()
    if args.checkpoint_every < 0 or args.checkpoint_minutes < 0:
        raise ParameterError(f"--checkpoint-every = {args.checkpoint_every}, --checkpoint-minutes"
                             f" = {args.checkpoint_minutes} are not allowed: both must be >= 0")
    return Checkpointer(args.checkpoint or f"{args.out}.checkpoint",
                        every_steps=args.checkpoint_every,
                        every_seconds=60.0 * args.checkpoint_minutes)


def _relax(args) -> None:
    params = Params(n_side=args.n_side, kappa=args.kappa, mach=args.mach, gamma=args.gamma,
                    seed=args.seed, rho0=args.rho0, box_length=args.box_length,
                    shear_rate=args.shear_rate, skin=args.skin)
    state = relax(params, eta0=args.relax_eta0, displacement=args.displacement,
                  order_tol=args.order_tol, calm_tol=args.calm_tol, max_steps=args.max_steps,
                  progress=not args.quiet, checkpoint=(checkpoint := _checkpointer(args)))
    write_dataset(state, args.out)
    checkpoint.remove()


def _shear(args) -> None:
    state = read_dataset(args.state, kind="state")
    changes = {"eta0": args.eta0, "dt": args.dt}
    if args.skin is not None:
        changes["skin"] = args.skin
    params = state_params(state, **changes)
    checkpoint = _checkpointer(args)
    try:
        series = shear(state, params, steps=args.steps, sample_every=args.sample_every,
                       accel_every=args.accel_every, snapshot_every=args.snapshot_every,
                       dt_factor=args.dt_factor, progress=not args.quiet, inputs=[args.state],
                       checkpoint=checkpoint)
    except SimulationError as err:
        if args.on_failure != "record" or err.partial is None:
            raise
        write_dataset(err.partial, args.out)
        checkpoint.remove()
        print(f"sph shear: failed: {err}\nsph shear: the partial series, marked "
              f"status = failed, is in {args.out}", file=sys.stderr)
        return
    write_dataset(series, args.out)
    checkpoint.remove()


def _analyse(args) -> None:
    from .campaign import analyse_run
    from .provenance import provenance_attrs

    point = analyse_run(read_dataset(args.series, kind="series"), bins=args.bins, span=args.span)
    point.attrs.update(provenance_attrs({"bins": args.bins, "span": args.span},
                                        inputs=[args.series], what="Analysis of one SPH run"))
    write_dataset(point, args.out)


def _timestep_check(args) -> None:
    from pathlib import Path

    from .campaign import open_points, timestep_check, timestep_table

    points = open_points(args.points)
    check = timestep_check(points, args.dt_factor, args.n_sigma)
    write_dataset(check, args.out)
    Path(args.csv).write_text(timestep_table(points, check))


def _summarize(args) -> None:
    from .campaign import open_points, summarize

    check = read_dataset(args.timestep, kind="timestep_check")
    summary = summarize(open_points(args.points), check, json.loads(args.config_json),
                        inputs=[*args.points, args.timestep])
    write_dataset(summary, args.out)


def _figures(args) -> None:
    from . import figures

    style = {"title": args.title, "quick_look": args.quick_look}
    if args.figure == "wave":
        if not (args.waves and args.summary):
            raise ParameterError("the wave figure needs --waves and --summary")
        fig = figures.fig_wave(read_dataset(args.waves, kind="wave_summary"),
                               read_dataset(args.summary, kind="summary"), **style)
    elif args.figure == "kappa":
        if not args.resolution:
            raise ParameterError("the kappa figure needs --resolution")
        fig = figures.fig_kappa(read_dataset(args.resolution, kind="resolution_summary"), **style)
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
        elif args.figure == "profile":
            fig = figures.fig_profile(summary, **style)
        else:
            fig = getattr(figures, args.figure)(summary, **style)
    figures.save(fig, args.out)


def _wave(args) -> None:
    from .wave import shear_wave

    state = read_dataset(args.state, kind="state")
    wave = shear_wave(state, state_params(state, eta0=args.eta0), amplitude=args.amplitude,
                      decay_times=args.decay_times, max_steps=args.max_steps,
                      sample_every=args.sample_every, progress=not args.quiet,
                      inputs=[args.state])
    write_dataset(wave, args.out)


def _wave_summary(args) -> None:
    from .campaign import wave_summary

    write_dataset(wave_summary([read_dataset(p, kind="wave") for p in args.waves],
                               inputs=args.waves), args.out)


def _resolution_summary(args) -> None:
    from .campaign import resolution_summary

    write_dataset(resolution_summary([read_dataset(p, kind="point") for p in args.points],
                                     json.loads(args.config_json), inputs=args.points), args.out)


def _findings(args) -> None:
    from pathlib import Path

    from .findings import findings_html, paper_findings, resolution_findings

    findings = paper_findings(read_dataset(args.summary, kind="summary"))
    if args.resolution:
        findings += resolution_findings(read_dataset(args.resolution, kind="resolution_summary"))
    Path(args.out).write_text(findings_html(findings, args.title))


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
        {"relax": _relax, "shear": _shear, "info": _info, "analyse": _analyse,
         "timestep-check": _timestep_check, "summarize": _summarize,
         "figures": _figures, "wave": _wave, "wave-summary": _wave_summary,
         "resolution-summary": _resolution_summary,
         "findings": _findings}[args.command](args)
    except (ParameterError, FileContractError) as err:
        print(f"sph {args.command}: error: {err}", file=sys.stderr)
        return 2
    except RunInterrupted as err:
        print(f"sph {args.command}: {err}", file=sys.stderr)
        return 128 + err.signum
    except (RelaxationError, SimulationError) as err:
        print(f"sph {args.command}: failed: {err}", file=sys.stderr)
        if getattr(err, "partial", None) is not None:
            kept = write_dataset(err.partial, f"{args.out}.failed.nc")
            print(f"sph {args.command}: the partial series, marked failed, is in {kept}",
                  file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
