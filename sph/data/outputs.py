"""Claiming the files a command will write, before it does any work.

A command's outputs must not be one of its inputs or each other (a run that
writes its series over its own state or checkpoint loses data), their folder
must be writable (found out before the first step, not after an hour), and no
other process may be writing the same output: each output is locked, with
``fcntl.flock`` on ``OUT.lock`` (released by the kernel when the holder dies, so
a crash leaves no stale lock), and the lock file names its holder.

An output is a regular file or a new name: a symbolic link, a device or a pipe under
that name is refused (an atomic write would replace it), as is a name that is another
output's lock or checkpoint (``.lock``, ``.checkpoint``), or one too long for the
files written beside it.
"""

import contextlib
import fcntl
import os
import socket
import stat
import sys
from pathlib import Path

from ..errors import ParameterError, WriteFailed
from .netcdf import free_space

#: what the package writes beside an output OUT: OUT.lock, OUT.checkpoint and the
#: temporary files of atomic writes (.OUT.checkpoint.tmp-PID), in bytes at most
_BESIDE = len(".checkpoint") + len("..tmp-") + 7
#: endings that name the files written beside another output
RESERVED = (".lock", ".checkpoint")
#: the lock files this process holds now
_HELD: set[Path] = set()


def release_claims() -> None:
    """Remove every lock file this process holds (a signal handler about to exit at once;
    the kernel drops the locks themselves with the process)."""
    for lock in list(_HELD):
        lock.unlink(missing_ok=True)


def _same(a: Path, b: Path) -> bool:
    if a.exists() and b.exists():
        return os.path.samefile(a, b)
    return a.resolve() == b.resolve()


def _kind(mode: int) -> str | None:
    """What a file that is not a regular file is, in words (None for a regular file)."""
    for test, name in ((stat.S_ISCHR, "a character device"), (stat.S_ISBLK, "a block device"),
                       (stat.S_ISFIFO, "a named pipe"), (stat.S_ISSOCK, "a socket")):
        if test(mode):
            return name
    return None


def _new_or_regular(option: str, path: Path, checkpoint: bool) -> None:
    """Refuse an output name that an atomic write must not replace, or that would clash
    with the files written beside an output."""
    try:
        name = os.fsencode(path.name).decode("utf-8")
    except UnicodeDecodeError:
        raise ParameterError(f"{option} {str(path)!r}: the file name is not valid UTF-8 text; "
                             "give a name in UTF-8") from None
    if path.is_symlink():
        raise ParameterError(f"{option} {path}: is a symbolic link (to {os.readlink(path)}); "
                             "give the file it points to, or remove the link")
    if path.exists() and not path.is_dir() and (what := _kind(path.stat().st_mode)):
        raise ParameterError(f"{option} {path}: is {what}, not a regular file; give a file name")
    if not checkpoint and name.endswith(RESERVED):
        raise ParameterError(f"{option} {path}: a name ending in {' or '.join(RESERVED)} is "
                             "another output's lock or checkpoint; give another name")
    folder = next((p for p in (path.parent, *path.parent.parents) if p.exists()), Path("/"))
    try:
        most = os.pathconf(folder, "PC_NAME_MAX")
    except (OSError, ValueError):
        most = 255
    if len(os.fsencode(name)) + _BESIDE > most:
        raise ParameterError(f"{option} {path}: the file name is {len(os.fsencode(name))} "
                             f"bytes, too long: at most {most - _BESIDE} (its lock, checkpoint "
                             f"and temporary files add up to {_BESIDE}, of {most} allowed)")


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
        _new_or_regular(option, path, checkpoint=option == "--checkpoint")
        _writable_folder(option, path)
    with contextlib.ExitStack() as stack:
        for option, path in outputs.items():
            stack.enter_context(_locked(option, path))
        yield


@contextlib.contextmanager
def _locked(option: str, path: Path):
    lock = path.with_name(path.name + ".lock")
    try:
        handle = open(lock, "a+b", buffering=0)  # unbuffered: a full disk fails the write
    except OSError as err:                        # itself, never the close
        raise ParameterError(f"{option} {path}: cannot write in its folder ({err.strerror})") from None
    with handle:
        try:
            fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            handle.seek(0)
            holder = handle.read().decode(errors="replace").strip() or "another process"
            raise ParameterError(f"{option} {path} is being written by {holder}: wait for it to "
                                 "finish, or write elsewhere") from None
        holder = (f"process {os.getpid()} on {socket.gethostname()} "
                  f"({' '.join(Path(sys.argv[0]).name.split() + sys.argv[1:])})\n")
        try:
            handle.seek(0)
            handle.truncate()
            handle.write(os.fsencode(holder))
        except OSError as err:
            lock.unlink(missing_ok=True)
            raise WriteFailed(f"{option} {path}: cannot write its lock {lock} ({err.strerror}; "
                              f"{free_space(lock.parent)} there)") from None
        _HELD.add(lock)
        try:
            yield
        finally:
            lock.unlink(missing_ok=True)
            _HELD.discard(lock)
