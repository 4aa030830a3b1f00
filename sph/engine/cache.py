"""Where numba caches the compiled kernels: one directory per version of the engine.

numba invalidates a cached function only when *its own* file changes, not when a
function it calls (in another module) does; a stale cache then runs old code.
Keying the cache directory on the sha256 of the engine's sources (the only code
numba compiles) makes any engine edit start from a fresh cache, and leaves it warm
across edits elsewhere. An explicit NUMBA_CACHE_DIR is respected.
"""

import hashlib
import os
import sys
from pathlib import Path

ENGINE_DIR = Path(__file__).resolve().parent


def sources_sha256(paths, root: Path) -> str:
    """sha256 over source files in path order, each preceded by its path relative to ``root``."""
    digest = hashlib.sha256()
    for path in sorted(Path(p) for p in paths):
        digest.update(path.relative_to(root).as_posix().encode())
        digest.update(path.read_bytes())
    return digest.hexdigest()


def engine_fingerprint() -> str:
    """sha256 of the engine's sources, sph/engine/*.py."""
    return sources_sha256(ENGINE_DIR.glob("*.py"), ENGINE_DIR.parent)


def use_fingerprinted_cache() -> Path:
    """Point numba's cache at ~/.cache/sph-viscosity/numba-<engine fingerprint> unless set."""
    if os.environ.get("NUMBA_CACHE_DIR"):
        return Path(os.environ["NUMBA_CACHE_DIR"])
    base = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache")
    path = base / "sph-viscosity" / f"numba-{engine_fingerprint()[:16]}"
    os.environ["NUMBA_CACHE_DIR"] = str(path)  # also for child processes
    if "numba" in sys.modules:  # imported before us: its config is already read
        sys.modules["numba"].config.CACHE_DIR = str(path)
    return path
