"""Code fingerprints of the campaign's stages, derived from what each stage imports.

A stage's fingerprint is the sha256 of the sources of the modules its entry
modules import, directly or through others, found by reading their import
statements (every ``import`` and ``from ... import`` of ``sph``, at module level or
inside functions, and the ``__init__`` of every package on the way). The workflow
passes it to each rule as a parameter, so Snakemake re-runs a stage exactly when
code it runs has changed: an edit to a figure module only redraws, an edit to the
analysis re-analyses, an edit to the engine re-runs the simulations.

The command-line entry :mod:`sph.cli` dispatches to the commands by name, so each
command module is an entry of its own stage and the dispatcher's own text is in
every stage.
"""

import ast
from functools import cache
from pathlib import Path

from ..engine.cache import engine_fingerprint, sources_sha256

PACKAGE = "sph"
PACKAGE_DIR = Path(__file__).resolve().parents[1]

#: entry modules of each stage of a campaign; "engine" (the compiled code, which keys
#: the numba cache and its warm-up) is the engine package, which imports nothing else
STAGES = {
    "run": ("sph.cli", "sph.cli.runs"),
    "precision": ("sph.cli", "sph.cli.precision"),
    "equivalence": ("sph.cli", "sph.cli.equivalence"),
    "analysis": ("sph.cli", "sph.cli.analysis"),
    "figures": ("sph.cli", "sph.cli.figures"),
}


def module_file(name: str) -> Path | None:
    """Source file of module ``name`` of the package (its __init__ for a package)."""
    parts = name.split(".")
    if parts[0] != PACKAGE:
        return None
    base = PACKAGE_DIR.joinpath(*parts[1:])
    for candidate in (base / "__init__.py", base.with_suffix(".py")):
        if candidate.is_file():
            return candidate
    return None


def _imported(name: str, path: Path) -> set[str]:
    """Modules of the package that module ``name`` (at ``path``) imports."""
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found = set()
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            found.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[: len(base) - node.level + 1]
                source = ".".join(base + ([node.module] if node.module else []))
            else:
                source = node.module or ""
            found.add(source)
            found.update(f"{source}.{alias.name}" for alias in node.names)  # submodules
    return {m for m in found if module_file(m) is not None}


@cache
def import_closure(entries: tuple[str, ...]) -> frozenset[Path]:
    """Source files of ``entries``, of every package module they import, recursively,
    and of the packages that contain them."""
    seen, todo = set(), list(entries)
    while todo:
        name = todo.pop()
        if name in seen or module_file(name) is None:
            continue
        seen.add(name)
        parents = name.split(".")
        todo.extend(".".join(parents[:k]) for k in range(1, len(parents)))
        todo.extend(_imported(name, module_file(name)))
    return frozenset(module_file(m) for m in seen)


def stage_sources(stage: str) -> frozenset[Path]:
    """Source files a campaign stage runs (see :data:`STAGES`)."""
    if stage not in STAGES:
        raise ValueError(f"unknown stage {stage!r}: one of engine, {', '.join(STAGES)}")
    return import_closure(STAGES[stage])


def stage_fingerprint(stage: str) -> str:
    """sha256 of the sources of ``stage``; for "engine", that of the engine package
    (:func:`sph.engine.cache.engine_fingerprint`, the key of the numba cache)."""
    if stage == "engine":
        return engine_fingerprint()
    return sources_sha256(stage_sources(stage), PACKAGE_DIR.parent)
