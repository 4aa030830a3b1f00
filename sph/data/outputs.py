"""Claiming the files a command will write, before it does any work.

A command's outputs must not be one of its inputs or each other (a run that
writes its series over its own state or checkpoint loses data), their folder
must be writable (found out before the first step, not after an hour), and no
other process may be writing the same output: each output is locked, with
``fcntl.flock`` on ``OUT.lock`` (released by the kernel when the holder dies, so
a crash leaves no stale lock), and the lock file names its holder.
"""

import contextlib
import fcntl
import os
import socket
import sys
from pathlib import Path

from ..errors import ParameterError


def _same(a: Path, b: Path) -> bool:
    if a.exists() and b.exists():
        return os.path.samefile(a, b)
    return a.resolve() == b.resolve()


def _writable_folder(option: str, path: Path) -> None:
    if path.is_dir():
        raise ParameterError(f"{option} {path}: is a folder; give a file name")
    folder = path.parent
    above = next((p for p in (folder, *folder.parents) if p.exists()), None)
    if above is not None and not above.is_dir():
        raise ParameterError(f"{option} {path}: {above} is a file, not a folder")
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        raise ParameterError(f"{option} {path}: cannot create its folder ({err.strerror})") from None
    if not os.access(folder, os.W_OK | os.X_OK):
        raise ParameterError(f"{option} {path}: its folder {folder} is not writable")


@contextlib.contextmanager
def claimed(outputs: dict[str, Path], inputs: dict[str, Path]):
    """Check and lock ``outputs`` (option -> path) against ``inputs`` for the ``with`` body.

    Raises :class:`~sph.errors.ParameterError` naming the option when an output is
    an input, two outputs are the same file, a folder cannot be written, or another
    process holds an output.
    """
    outputs = {k: Path(v) for k, v in outputs.items() if v is not None}
    inputs = {k: Path(v) for k, v in inputs.items() if v is not None}
    names = list(outputs)
    for i, (option, path) in enumerate(outputs.items()):
        for other, source in inputs.items():
            if _same(path, source):
                raise ParameterError(f"{option} {path} is also the input {other}: it would be "
                                     "overwritten; write the output elsewhere")
        for other in names[i + 1:]:
            if _same(path, outputs[other]):
                raise ParameterError(f"{option} and {other} are the same file {path}: one "
                                     "would overwrite the other")
        _writable_folder(option, path)
    with contextlib.ExitStack() as stack:
        for option, path in outputs.items():
            stack.enter_context(_locked(option, path))
        yield


@contextlib.contextmanager
def _locked(option: str, path: Path):
    lock = path.with_name(path.name + ".lock")
    try:
        handle = open(lock, "a+")
    except OSError as err:
        raise ParameterError(f"{option} {path}: cannot write in its folder ({err.strerror})") from None
    with handle:
        try:
            fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            handle.seek(0)
            holder = handle.read().strip() or "another process"
            raise ParameterError(f"{option} {path} is being written by {holder}: wait for it to "
                                 "finish, or write elsewhere") from None
        handle.seek(0)
        handle.truncate()
        handle.write(f"process {os.getpid()} on {socket.gethostname()} "
                     f"({' '.join(Path(sys.argv[0]).name.split() + sys.argv[1:])})\n")
        handle.flush()
        try:
            yield
        finally:
            lock.unlink(missing_ok=True)
