"""Where numba caches the compiled kernels: one directory per version of the sources.

numba invalidates a cached function only when *its own* file changes, not when a
function it calls (in another module) does; a stale cache then runs old code.
Keying the cache directory on the sha256 of all the package's sources makes any
edit start from a fresh cache. An explicit NUMBA_CACHE_DIR is respected.
"""

import os
import sys
from pathlib import Path

from .provenance import code_fingerprint


def use_fingerprinted_cache() -> Path:
    """Point numba's cache at ~/.cache/sph-viscosity/numba-<fingerprint> unless set."""
    if os.environ.get("NUMBA_CACHE_DIR"):
        return Path(os.environ["NUMBA_CACHE_DIR"])
    base = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache")
    path = base / "sph-viscosity" / f"numba-{code_fingerprint()[:16]}"
    os.environ["NUMBA_CACHE_DIR"] = str(path)  # also for child processes
    if "numba" in sys.modules:  # imported before us: its config is already read
        sys.modules["numba"].config.CACHE_DIR = str(path)
    return path
