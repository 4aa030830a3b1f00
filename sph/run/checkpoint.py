"""Checkpoints: a run saves itself periodically and on SIGTERM/SIGINT, and resumes.

A checkpoint holds everything a run needs to continue bit for bit (the
integrator's arrays and counters, the records so far), plus the sha256 of the
run's identity (its configuration and input), so that a checkpoint is never
resumed by a different run. It is written atomically like every other file
and removed once the run's output is complete.
"""

import contextlib
import hashlib
import json
import signal
import time
from pathlib import Path

import numpy as np
import xarray as xr

from ..data.netcdf import read_dataset, write_dataset
from ..errors import FileContractError


def run_identity(config: dict, *arrays: np.ndarray) -> str:
    """sha256 of a run's configuration and input arrays: a checkpoint resumes only its own run."""
    digest = hashlib.sha256(json.dumps(config, sort_keys=True, default=str).encode())
    for a in arrays:
        digest.update(np.ascontiguousarray(a).tobytes())
    return digest.hexdigest()


class _Stop:
    requested: int | None = None


@contextlib.contextmanager
def deferred_signals():
    """Turn SIGTERM and SIGINT into a flag the run checks between blocks of steps."""
    stop = _Stop()

    def handler(signum, frame):
        stop.requested = signum

    try:
        previous = {s: signal.signal(s, handler) for s in (signal.SIGTERM, signal.SIGINT)}
    except ValueError:  # not the main thread: no handlers, no deferral
        yield stop
        return
    try:
        yield stop
    finally:
        for s, h in previous.items():
            signal.signal(s, h)


def _to_dataset(payload: dict, identity: str) -> xr.Dataset:
    ds = xr.Dataset(attrs={"sph_kind": "checkpoint", "run_identity": identity})
    for name, value in payload.items():
        if isinstance(value, np.ndarray):
            ds[name] = ([f"{name}_{k}" for k in range(value.ndim)], value)
        else:
            ds.attrs[f"value_{name}"] = value
    return ds


def _from_dataset(ds: xr.Dataset) -> dict:
    payload = {name: ds[name].values for name in ds.data_vars}
    payload.update({k[len("value_"):]: (v.item() if hasattr(v, "item") else v)
                    for k, v in ds.attrs.items() if k.startswith("value_")})
    return payload


class Checkpointer:
    """Saves a run to ``path`` every ``every_steps`` steps and/or ``every_seconds``.

    ``path`` None disables checkpoints. :meth:`load` returns the saved payload
    (a dict of arrays and numbers) or None when there is none to resume.
    """

    def __init__(self, path=None, every_steps: int = 0, every_seconds: float = 600.0):
        self.path = None if path is None else Path(path)
        self.identity = ""  # set by the run: sha256 of its configuration and input
        self.every_steps = int(every_steps)
        self.every_seconds = float(every_seconds)
        self._last_time = time.monotonic()
        self._last_step = 0

    def load(self) -> dict | None:
        if self.path is None or not self.path.is_file():
            return None
        try:
            ds = read_dataset(self.path, kind="checkpoint")
        except FileContractError as err:
            raise FileContractError(f"the checkpoint {err}; delete it to start the run afresh") from None
        if ds.attrs.get("run_identity") != self.identity:
            raise FileContractError(
                f"{self.path}: checkpoint of another run (its configuration or input differs); "
                "delete it to start afresh")
        payload = _from_dataset(ds)
        self._last_step = int(payload.get("steps", 0))
        return payload

    @contextlib.contextmanager
    def reading(self):
        """Around the code that resumes from :meth:`load`'s payload: a payload that lacks
        what the run needs is a damaged checkpoint, said in one line."""
        try:
            yield
        except (KeyError, ValueError, IndexError, TypeError) as err:
            raise FileContractError(f"{self.path}: the checkpoint is incomplete or damaged "
                                    f"({type(err).__name__}: {err}); delete it to start the "
                                    "run afresh") from None

    def due(self, steps: int) -> bool:
        if self.path is None:
            return False
        by_steps = self.every_steps > 0 and steps - self._last_step >= self.every_steps
        by_time = self.every_seconds > 0 and time.monotonic() - self._last_time >= self.every_seconds
        return by_steps or by_time

    def save(self, payload: dict, steps: int) -> None:
        if self.path is None:
            return
        write_dataset(_to_dataset(payload, self.identity), self.path)
        self._last_time = time.monotonic()
        self._last_step = steps

    def remove(self) -> None:
        if self.path is not None:
            self.path.unlink(missing_ok=True)
