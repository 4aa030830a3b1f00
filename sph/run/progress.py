"""Progress with an ETA on stderr: one updating line on a terminal, plain lines otherwise."""

import sys
import time


class Progress:
    """Report ``done`` of ``total`` steps; at most every ``every`` seconds off a terminal."""

    def __init__(self, total: int, label: str, stream=None, every: float = 30.0,
                 enabled: bool = True):
        self.total = max(int(total), 1)
        self.label = label
        self.stream = stream if stream is not None else sys.stderr
        self.tty = bool(getattr(self.stream, "isatty", lambda: False)())
        self.every = 0.5 if self.tty else every
        self.enabled = enabled
        self.start = time.monotonic()
        self.last = -float("inf")
        self.shown = None  # the ``done`` of the last line written

    def update(self, done: int, extra: str = "") -> None:
        now = time.monotonic()
        if not self.enabled or (now - self.last < self.every and done < self.total):
            return
        self.last, self.shown = now, done
        elapsed = now - self.start
        rate = done / elapsed if elapsed > 0 else 0.0
        eta = (self.total - done) / rate if rate > 0 else float("inf")
        line = (f"{self.label}: {done}/{self.total} steps ({100 * done / self.total:.0f}%), "
                f"{rate:.0f} steps/s, ETA {_clock(eta)}{', ' + extra if extra else ''}")
        if self.tty:
            self.stream.write("\r" + line + ("\n" if done >= self.total else ""))
        else:
            self.stream.write(line + "\n")
        self.stream.flush()

    def finish(self, done: int) -> None:
        """Final line: ``done`` becomes the total (a run may stop before its cap); none
        when the last line already said all ``done`` of the total."""
        if self.shown == done >= self.total:
            return
        self.total = max(int(done), 1)
        self.last = -float("inf")
        self.update(done)


def _clock(seconds: float) -> str:
    if seconds == float("inf"):
        return "?"
    seconds = int(round(seconds))
    return f"{seconds // 3600:d}:{seconds // 60 % 60:02d}:{seconds % 60:02d}"
