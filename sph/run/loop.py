"""The run loop that the relaxation, the sheared run and the shear wave share.

A driver (a subclass of :class:`RunLoop`) holds the physics of one kind of run: the
engine it starts from, one block of steps and what it records after it, when it stops,
and the dataset it writes. The loop holds the rest, the same for every kind:

- it starts from the driver's engine, or resumes bit for bit from the run's own
  checkpoint (one whose identity, the sha256 of the run's configuration and input
  arrays, is this run's);
- after each block it writes a progress line, asks the driver whether to stop, and
  else saves a checkpoint when the schedule says so;
- SIGTERM or SIGINT wait for the end of the block; the run then saves a checkpoint and
  raises :class:`~sph.errors.RunInterrupted` (the CLI exits 128 + the signal);
- the output carries its provenance: configuration, inputs, start time, and the wall
  time of every part of a resumed run.
"""

import abc
import time

import xarray as xr

from ..data.provenance import now, provenance_attrs
from ..engine.integrate import Integrator
from ..engine.state import Setup
from ..errors import RunInterrupted
from .checkpoint import Checkpointer, deferred_signals, run_identity
from .progress import Progress


class RunLoop(abc.ABC):
    """One run of the engine ``setup``.

    ``config`` says what makes the run this run: it is the checkpoint's identity (with
    ``identity_arrays``, the run's input) and the provenance's configuration.
    ``max_steps`` is the most the run takes (the progress lines' total); ``label`` names
    the run in them and ``title`` its output. ``inputs`` are paths whose sha256 goes into
    the provenance. Without a ``checkpoint`` (or with one of no path) nothing is saved.
    """

    def __init__(self, setup: Setup, config: dict, *, max_steps: int, label: str, title: str,
                 inputs=(), identity_arrays=(), checkpoint: Checkpointer | None = None,
                 progress: bool = True):
        self.setup, self.config = setup, config
        self.max_steps, self.label, self.title, self.inputs = max_steps, label, title, inputs
        self.identity_arrays = identity_arrays
        self.checkpoint = checkpoint or Checkpointer()
        self.progress = progress
        self.started, self._clock, self._earlier_seconds = now(), time.perf_counter(), 0.0
        self.engine: Integrator | None = None
        self.resumed = False

    # -- the driver's physics

    @abc.abstractmethod
    def start(self) -> Integrator:
        """The engine of a run that starts afresh."""

    @abc.abstractmethod
    def load(self, saved: dict) -> None:
        """Take the records back from a checkpoint's payload ``saved``."""

    @abc.abstractmethod
    def records(self) -> dict:
        """The records so far, for a checkpoint (arrays and numbers)."""

    @abc.abstractmethod
    def advance(self) -> None:
        """One block of steps of ``self.engine`` and the records after it; raises
        :class:`~sph.errors.RunFailed` with the diagnosis when the run fails."""

    def note(self) -> str:
        """What the progress line adds after the block."""
        return ""

    @abc.abstractmethod
    def stop_reason(self) -> str | None:
        """Why the run stops after this block, or None to go on."""

    @abc.abstractmethod
    def output(self, stop_reason: str) -> xr.Dataset:
        """The run's dataset, its provenance aside."""

    def provenance_config(self) -> dict:
        """The configuration the provenance records: ``config``, unless the driver adds
        what the run found."""
        return self.config

    # -- the loop

    def wall_seconds(self) -> float:
        """Wall time of the run so far [s], every part of a resumed run included."""
        return self._earlier_seconds + time.perf_counter() - self._clock

    def with_provenance(self, ds: xr.Dataset) -> xr.Dataset:
        """``ds`` with the provenance attributes of this run, written now."""
        ds.attrs.update(provenance_attrs(self.provenance_config(), inputs=self.inputs,
                                         started=self.started,
                                         wall_seconds=self.wall_seconds(), what=self.title))
        return ds

    def run(self) -> xr.Dataset:
        """Start or resume, step until the driver stops, and return the output."""
        self.checkpoint.identity = run_identity(self.config, *self.identity_arrays)
        saved = self.checkpoint.load()
        if saved is None:
            self.engine = self.start()
        else:
            with self.checkpoint.reading():
                self.engine = Integrator.restore(self.setup, saved)
                self.load(saved)
                self.started, self._earlier_seconds = saved["time_start"], saved["wall_seconds"]
            self.resumed = True
        report = Progress(self.max_steps, self.label, enabled=self.progress)
        with deferred_signals() as stop:
            while True:
                self.advance()
                report.update(self.engine.steps, self.note())
                # before a checkpoint, so that a resumed run asks where this one would have
                reason = self.stop_reason()
                if reason:
                    break
                if stop.requested or self.checkpoint.due(self.engine.steps):
                    self.checkpoint.save({**self.engine.save(), **self.records(),
                                          "time_start": self.started,
                                          "wall_seconds": self.wall_seconds()},
                                         self.engine.steps)
                    if stop.requested:
                        raise RunInterrupted(stop.requested, self.checkpoint.path)
        report.finish(self.engine.steps)
        return self.with_provenance(self.output(reason))
