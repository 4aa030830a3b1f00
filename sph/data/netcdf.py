"""netCDF files through xarray: atomic writes and checked reads.

A file is written to a temporary name in the target directory and renamed
into place only once complete, so a killed run never leaves a file that
looks finished. Every file names what it holds in the ``sph_kind``
attribute, and reading checks it against the contract (:mod:`sph.data.contract`).
"""

import json
import os
from pathlib import Path

import numpy as np
import xarray as xr

from ..errors import FileContractError
from .contract import REQUIRED


def _netcdf_safe(value):
    if isinstance(value, bool | np.bool_):
        return int(value)
    if isinstance(value, dict | list | tuple):
        return json.dumps(value, sort_keys=True, default=str)
    return value


def write_dataset(ds: xr.Dataset, path) -> Path:
    """Write ``ds`` to ``path`` atomically (temporary file, fsync, rename)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    ds = ds.copy()
    ds.attrs = {k: _netcdf_safe(v) for k, v in ds.attrs.items() if v is not None}
    tmp = path.with_name(f".{path.name}.tmp-{os.getpid()}")
    try:
        ds.to_netcdf(tmp, engine="netcdf4")
        with open(tmp, "rb") as f:
            os.fsync(f.fileno())
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)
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
    if found == "state" and not all(np.all(np.isfinite(ds[v].values)) for v in REQUIRED[found]):
        raise FileContractError(f"{path}: a state file with non-finite positions or velocities")
    return ds
