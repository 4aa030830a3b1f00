"""The errors a user can meet, by what the command line does with them.

:class:`InputError`: a parameter, file or config is not allowed (exit 2, one line
naming it). :class:`RunFailed`: a run did not reach its goal (exit 1, with the
diagnosis; ``partial`` keeps what it had recorded). :class:`RunInterrupted`:
SIGTERM or SIGINT arrived and the run saved a checkpoint (exit 128 + signal).
:class:`WriteFailed`: an output could not be written, a full disk say (exit 1; nothing
half-written is left under its name).
"""

import signal

import numpy as np


class InputError(ValueError):
    """An input is not allowed; the message names it, its value and what is allowed."""


class ParameterError(InputError):
    """A parameter is out of its allowed range; the message names it."""


class FileContractError(InputError):
    """A file is unreadable, or not the kind of file expected."""


class ConfigError(InputError):
    """A campaign configuration is not allowed; the message names the key and the value."""


def positive_int(name, value, minimum=1):
    """``value`` as an int, or :class:`ParameterError` naming ``name`` unless an integer >= minimum."""
    if not isinstance(value, int | np.integer) or isinstance(value, bool) or value < minimum:
        raise ParameterError(f"{name} = {value!r} is not allowed: an integer >= {minimum} is required")
    return int(value)


class RunFailed(RuntimeError):
    """A run did not reach its goal; ``partial`` holds what it had recorded, if anything."""

    def __init__(self, message: str, partial=None):
        super().__init__(message)
        self.partial = partial


class RelaxationError(RunFailed):
    """The prerun did not reach a disordered, calm state within its step cap."""


class SimulationError(RunFailed):
    """A run became unphysical; ``partial`` holds what it had recorded, marked failed."""


class RunInterrupted(RuntimeError):
    """SIGTERM or SIGINT arrived; the run saved a checkpoint and stopped."""

    def __init__(self, signum: int, path):
        self.signum = signum
        name = signal.Signals(signum).name
        super().__init__(f"stopped by {name}; checkpoint saved to {path}: run the same command "
                         "again to resume" if path is not None else
                         f"stopped by {name}; no checkpoint was kept (checkpoints are off): the "
                         "same command again starts afresh")


class WriteFailed(OSError):
    """An output could not be written (a full disk, say); the message names the path and
    the free space there. The file under that name, if any, is as it was before."""
