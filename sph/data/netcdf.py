"""Files written atomically, and netCDF files read with their contract checked.

Every output (netCDF through xarray, text, figures) is written to a temporary name in
the target folder and renamed into place only once complete, so that a killed run or
a full disk never leaves a file that looks finished; a write that fails says so in one
line, with the free space. Every netCDF file names what it holds in the ``sph_kind``
attribute, and reading checks it against the contract (:mod:`sph.data.contract`).
"""

import contextlib
import errno
import json
import os
import shutil
from pathlib import Path

import numpy as np
import xarray as xr

from ..errors import FileContractError, WriteFailed
from .contract import REQUIRED


def free_space(folder) -> str:
    """The space left for a file in ``folder``, in words (``"12 kB free"``)."""
    try:
        free = shutil.disk_usage(folder).free
    except OSError:
        return "free space unknown"
    for unit, size in (("GB", 1e9), ("MB", 1e6), ("kB", 1e3)):
        if free >= size:
            return f"{free / size:.3g} {unit} free"
    return f"{free} bytes free"


#: the temporary files of the atomic writes under way in this process
_WRITING: set[Path] = set()


def abandon_writes() -> None:
    """Remove the temporary files of the writes under way (a signal handler about to exit
    at once): what stands under the final names stays as it was."""
    for tmp in list(_WRITING):
        tmp.unlink(missing_ok=True)


@contextlib.contextmanager
def atomic(path):
    """A temporary path beside ``path`` for the ``with`` body to write; fsynced and renamed
    to ``path`` when the body completes, removed if anything fails. A failed write (netCDF
    says "HDF error" for a full disk) raises :class:`WriteFailed` naming ``path`` and the
    free space, and leaves what stood under ``path`` as it was."""
    path = Path(path)
    tmp = path.with_name(f".{path.name}.tmp-{os.getpid()}")
    _WRITING.add(tmp)
    try:
        yield tmp
        with open(tmp, "rb") as f:
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except (OSError, RuntimeError) as err:
        full = getattr(err, "errno", None) == errno.ENOSPC or "HDF error" in str(err)
        reason = "no space left on the device" if full else (getattr(err, "strerror", None)
                                                             or str(err))
        raise WriteFailed(f"cannot write {path}: {reason} ({free_space(path.parent)} there); "
                          "nothing was written under that name") from None
    finally:
        tmp.unlink(missing_ok=True)
        _WRITING.discard(tmp)


def write_text(path, text: str) -> Path:
    """Write ``text`` to ``path`` atomically (see :func:`atomic`)."""
    with atomic(path) as tmp:
        tmp.write_text(text, encoding="utf-8")
    return Path(path)


def _netcdf_safe(value):
    if isinstance(value, bool | np.bool_):
        return int(value)
    if isinstance(value, dict | list | tuple):
        return json.dumps(value, sort_keys=True, default=str)
    return value


def write_dataset(ds: xr.Dataset, path) -> Path:
    """Write ``ds`` to ``path`` atomically (see :func:`atomic`)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    ds = ds.copy()
    ds.attrs = {k: _netcdf_safe(v) for k, v in ds.attrs.items() if v is not None}
    with atomic(path) as tmp:
        ds.to_netcdf(tmp, engine="netcdf4")
    return path


def read_dataset(path, kind: str | None = None) -> xr.Dataset:
    """Load a file written by this package; check its ``sph_kind`` if given."""
    path = Path(path)
    if path.is_dir():
        raise FileContractError(f"{path}: is a folder, not a file")
    if not path.is_file():
        raise FileContractError(f"{path}: no such file")
    try:
        with xr.open_dataset(path, engine="netcdf4") as ds:
            ds = ds.load()
    except Exception as err:  # netCDF4 raises OSError, ValueError, RuntimeError...
        raise FileContractError(f"{path}: not a readable netCDF file ({err})") from err
    found = ds.attrs.get("sph_kind")
    if kind is not None and found != kind:
        raise FileContractError(f"{path}: expected a {kind} file, found sph_kind = {found!r}")
    missing = [name for name in REQUIRED.get(found, ()) if name not in ds.variables]
    if missing:
        raise FileContractError(f"{path}: a {found} file without {', '.join(missing)} (an "
                                "older version's? make it again)")
    if found == "state":
        _check_state(path, ds)
    return ds


def _check_state(path: Path, ds: xr.Dataset) -> None:
    """A state's invariants: finite positions and velocities, and positions inside the box
    [0, L] (the particle count against n_side is the run's check). A state edited outside
    the package (positions times 1e6, say) would otherwise run to a wrong result."""
    if not all(np.all(np.isfinite(ds[v].values)) for v in REQUIRED["state"]):
        raise FileContractError(f"{path}: a state file with non-finite positions or velocities")
    length = ds.attrs.get("box_length")
    if isinstance(length, int | float | np.number) and np.isfinite(length) and length > 0:
        for name in ("x", "y"):
            values = ds[name].values
            if values.size and (values.min() < 0 or values.max() > length):
                raise FileContractError(
                    f"{path}: a state whose {name} runs over [{values.min():.6g}, "
                    f"{values.max():.6g}], outside the box [0, {length:g}]: not a state this "
                    "package wrote (make it again with sph relax)")
