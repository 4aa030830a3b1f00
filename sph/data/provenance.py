"""Provenance attributes: which code, parameters and inputs made a file.

Every file the package writes carries these as global netCDF attributes, in
the spirit of the CF and ACDD conventions (history, source, references).
"""

import datetime as _dt
import hashlib
import json
import platform
import subprocess
import sys
from importlib import metadata
from pathlib import Path

from ..engine.cache import sources_sha256

PACKAGE_DIR = Path(__file__).resolve().parents[1]
REFERENCE = ("M. Ellero, P. Espanol and N. A. Adams, Implicit atomistic viscosities in smoothed "
             "particle hydrodynamics, Phys. Rev. E 82, 046702 (2010), doi:10.1103/PhysRevE.82.046702")


def package_version() -> str:
    try:
        return metadata.version("sph-viscosity")
    except metadata.PackageNotFoundError:
        return "unknown"


def code_fingerprint() -> str:
    """sha256 over all the package's Python sources (``code_sha256`` of every file)."""
    return sources_sha256(PACKAGE_DIR.rglob("*.py"), PACKAGE_DIR.parent)


def _git(*args: str) -> str | None:
    try:
        out = subprocess.run(["git", "-C", str(PACKAGE_DIR), *args], capture_output=True,
                             text=True, timeout=10)
    except (OSError, subprocess.SubprocessError):
        return None
    return out.stdout.strip() if out.returncode == 0 else None


def git_state() -> tuple[str, int]:
    """(commit, dirty) of the checkout the package runs from; ('unknown', -1) outside git."""
    commit = _git("rev-parse", "HEAD")
    if commit is None:
        return "unknown", -1
    status = _git("status", "--porcelain", "--untracked-files=no", "--", ".")
    return commit, int(bool(status))


def machine() -> dict:
    """The CPU a run's compiled code was made for: its model (``/proc/cpuinfo``, else
    :func:`platform.processor`), the CPU that numba's LLVM compiles for and the vector
    extensions it may use (the host's, unless ``NUMBA_CPU_NAME`` says otherwise). Results
    are the same bit for bit only on one kind of CPU: LLVM vectorises for the host (AVX2
    on some machines, AVX-512 on others)."""
    import numba
    from llvmlite import binding

    model = platform.processor() or "unknown"
    try:
        with open("/proc/cpuinfo") as cpuinfo:
            model = next((line.split(":", 1)[1].strip() for line in cpuinfo
                          if line.startswith("model name")), model)
    except OSError:
        pass
    if numba.config.CPU_FEATURES:  # NUMBA_CPU_NAME / NUMBA_CPU_FEATURES override the host
        vectors = numba.config.CPU_FEATURES
    else:
        features = binding.get_host_cpu_features()
        vectors = " ".join(name for name in ("sse4.2", "avx", "avx2", "fma", "avx512f")
                           if features.get(name, False))
    return {"cpu_model": model, "llvm_cpu": numba.config.CPU_NAME or binding.get_host_cpu_name(),
            "cpu_vector_extensions": vectors}


def sha256_file(path) -> str:
    digest = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def now() -> str:
    return _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds")


def config_attrs(config: dict) -> dict:
    """The resolved configuration as a JSON string and its sha256."""
    text = json.dumps(config, sort_keys=True, default=str)
    return {"config_json": text, "config_sha256": hashlib.sha256(text.encode()).hexdigest()}


def provenance_attrs(config: dict, inputs=(), started: str | None = None,
                     wall_seconds: float | None = None, what: str = "") -> dict:
    """Global attributes for a file written now from ``config`` and ``inputs``."""
    import netCDF4
    import numba
    import numpy
    import xarray

    commit, dirty = git_state()
    end = now()
    command = " ".join([Path(sys.argv[0]).name, *sys.argv[1:]]) if sys.argv else ""
    attrs = {
        "Conventions": "CF-1.8, ACDD-1.3",
        "title": what,
        "source": f"sph-viscosity {package_version()} (git {commit}{' dirty' if dirty == 1 else ''})",
        "references": REFERENCE,
        "history": f"{end} {command}".strip(),
        "sph_version": package_version(),
        "git_commit": commit,
        "git_dirty": dirty,
        "code_sha256": code_fingerprint(),
        "python_version": platform.python_version(),
        "numpy_version": numpy.__version__,
        "numba_version": numba.__version__,
        "xarray_version": xarray.__version__,
        "netcdf4_version": netCDF4.__version__,
        "platform": platform.platform(),
        **machine(),
        "command_line": command,
        "time_start": started or end,
        "time_end": end,
    }
    if wall_seconds is not None:
        attrs["wall_seconds"] = float(wall_seconds)
    attrs.update(config_attrs(config))
    for i, path in enumerate(inputs):
        attrs[f"input_{i}_path"] = str(path)
        attrs[f"input_{i}_sha256"] = sha256_file(path)
    return attrs
