"""Command line (also ``python -m sph``): ``sph <command> ...``.

Runs (:mod:`sph.cli.runs`): ``sph relax``, ``sph shear``, ``sph wave``; a run to a
target precision (:mod:`sph.cli.precision`): ``sph shear-to-precision``; the time-step
check's repeat (:mod:`sph.cli.equivalence`): ``sph shear-to-equivalence``. Analysis
(:mod:`sph.cli.analysis`): ``sph analyse`` (one series -> one point file), ``sph
timestep-check``, ``sph summarize`` (points -> summary), ``sph study-summary``,
``sph wave-summary``, ``sph findings``, ``sph cost``. Figures (:mod:`sph.cli.figures`): ``sph
figures``. Any file (:mod:`sph.cli.info`): ``sph info``.

The command modules are found by name (:data:`COMMANDS`) and only the one a
command needs is imported, so that each is a stage of its own for the code
fingerprints (:mod:`sph.data.fingerprint`) and a run does not load the plotting code.
"""

import argparse
import importlib
import inspect
import os
import signal
import sys

from ..data.netcdf import abandon_writes
from ..data.outputs import claimed, release_claims
from ..errors import InputError, ParameterError, RunFailed, RunInterrupted, WriteFailed

#: command-line arguments that name files a command reads, and files it writes
INPUTS = ("state", "series", "points", "summary", "timestep", "resolution", "sizes", "replicas", "waves",
          "file", "continue_from", "reference")
OUTPUTS = ("out", "csv")

#: the module of each command
COMMANDS = {
    "relax": "runs", "shear": "runs", "wave": "runs", "shear-to-precision": "precision",
    "shear-to-equivalence": "equivalence",
    "analyse": "analysis", "timestep-check": "analysis", "summarize": "analysis",
    "study-summary": "analysis", "wave-summary": "analysis", "findings": "analysis",
    "cost": "analysis",
    "figures": "figures", "info": "info",
}


def default_of(function, name: str):
    """The default of keyword ``name`` of ``function``: the one source of a default that
    the Python API and the command line share."""
    return inspect.signature(function).parameters[name].default


def _files(args, names) -> dict:
    """Option name -> path of the file arguments ``names`` that ``args`` has."""
    files = {}
    for name in names:
        value = getattr(args, name, None)
        flag = (name if name in ("state", "series", "points", "file", "waves")
                else f"--{name.replace('_', '-')}")
        for k, path in enumerate(value if isinstance(value, list) else [value]):
            if path is not None:
                files[f"{flag}[{k}]" if isinstance(value, list) and len(value) > 1 else flag] = path
    if names is OUTPUTS and not getattr(args, "no_checkpoint", True):
        files["--checkpoint"] = args.checkpoint or f"{args.out}.checkpoint"
    return files


def parser(argv) -> argparse.ArgumentParser:
    """The parser with the commands of the module ``argv`` asks for (all for help)."""
    top = argparse.ArgumentParser(
        prog="sph", description="2D SPH (Lucy kernel) under Lees-Edwards shear: implicit "
        "atomistic viscosities after Ellero, Espanol & Adams, PRE 82, 046702 (2010). "
        "Units: box length L, density rho0 and shear rate set the scales.")
    sub = top.add_subparsers(dest="command", required=True)
    wanted = COMMANDS.get(argv[0]) if argv else None
    for name in dict.fromkeys(COMMANDS.values()):
        if wanted in (None, name):
            importlib.import_module(f"{__name__}.{name}").register(sub)
    return top


def _unwind(signum, frame):
    """SIGTERM or SIGINT outside a run's own handling (while a command loads, or numba
    compiles): remove the output locks and the temporary files of the writes under way,
    say so, and exit at once with 128 + signal. It never raises: an exception raised where
    the signal lands (inside a compile callback, say) can be swallowed, and the process
    would go on."""
    release_claims()
    abandon_writes()
    os.write(2, f"sph: stopped by {signal.Signals(signum).name} outside a run's steps; no "
                "partial output is left\n".encode())
    os._exit(128 + signum)


def _numba_threads_checked() -> None:
    """NUMBA_NUM_THREADS, if set, must be a whole number >= 1 (numba fails at import)."""
    value = os.environ.get("NUMBA_NUM_THREADS")
    if value is not None and not (value.strip().isdigit() and int(value) >= 1):
        raise ParameterError(f"NUMBA_NUM_THREADS = {value!r} is not allowed: a whole number "
                             ">= 1, or unset")


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    try:
        previous = {s: signal.signal(s, _unwind) for s in (signal.SIGTERM, signal.SIGINT)}
    except ValueError:  # not the main thread: signals are not ours to handle
        previous = {}
    try:
        try:
            _numba_threads_checked()
        except InputError as err:
            print(f"sph: error: {err}", file=sys.stderr)
            return 2
        args = parser(argv).parse_args(argv)
        return _run(args)
    finally:
        for number, handler in previous.items():
            signal.signal(number, handler)


def _run(args) -> int:
    """Run the command ``args`` names; its exit status, with errors as one line."""
    try:
        with claimed(_files(args, OUTPUTS), _files(args, INPUTS)):
            args.handler(args)
    except BrokenPipeError:  # the reader went away (sph info F | head): not an error
        _silence_stdout()
        return 0
    except WriteFailed as err:
        print(f"sph {args.command}: failed: {err}", file=sys.stderr)
        return 1
    except InputError as err:
        print(f"sph {args.command}: error: {err}", file=sys.stderr)
        return 2
    except RunInterrupted as err:
        print(f"sph {args.command}: {err}", file=sys.stderr)
        return 128 + err.signum
    except RunFailed as err:
        print(f"sph {args.command}: failed: {err}", file=sys.stderr)
        if err.partial is not None:
            from ..data.netcdf import write_dataset

            kept = write_dataset(err.partial, f"{args.out}.failed.nc")
            print(f"sph {args.command}: the partial series, marked failed, is in {kept}",
                  file=sys.stderr)
        return 1
    return 0


def write_stdout(text: str) -> None:
    """Write ``text`` to standard output and flush it, so that a full device (sph info F >
    /dev/full) is a :class:`WriteFailed` in one line, not a traceback at exit."""
    try:
        sys.stdout.write(text)
        sys.stdout.flush()
    except BrokenPipeError:
        raise
    except OSError as err:
        _silence_stdout()
        raise WriteFailed(f"cannot write to standard output ({err.strerror})") from None


def _silence_stdout() -> None:
    """Point standard output at /dev/null, so that the interpreter's last flush at exit
    does not fail again on what is left in its buffer."""
    os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
