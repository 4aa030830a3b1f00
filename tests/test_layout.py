"""The package's layers: what imports what, and the code fingerprints derived from it."""

from pathlib import Path

import pytest

from sph.data import fingerprint

PACKAGE_DIR = fingerprint.PACKAGE_DIR
#: the layers from the bottom; a module may import its own layer and those before it
LAYERS = ("errors", "engine", "data", "run", "analysis", "campaign", "cli")


def imported_layers(path: Path) -> set[str]:
    name = ".".join(path.relative_to(PACKAGE_DIR.parent).with_suffix("").parts)
    modules = fingerprint._imported(name.removesuffix(".__init__"), path)
    return {m.split(".")[1] for m in modules if m.count(".") >= 1}


def test_the_engine_imports_nothing_else_of_the_package():
    for path in (PACKAGE_DIR / "engine").glob("*.py"):
        assert imported_layers(path) <= {"engine"}, path.name


@pytest.mark.parametrize("layer", LAYERS[1:])
def test_arrows_point_down(layer):
    """No module imports a layer above its own (``sph/__init__`` and ``sph.bench`` sit
    outside the layers: the first loads names lazily, the second is a tool)."""
    allowed = set(LAYERS[: LAYERS.index(layer) + 1])
    for path in (PACKAGE_DIR / layer).glob("*.py"):
        assert imported_layers(path) <= allowed, (path.name, imported_layers(path) - allowed)


def test_stage_closures_follow_the_imports():
    """The run stage holds the engine and the drivers but no analysis, campaign or
    figure code (a run to a target precision, whose stage holds the analysis that stops
    it, is a command of its own); the analysis stage holds no engine kernel and no figure code; the
    figure stage holds no run code; the CLI modules of other stages are in none."""
    names = {stage: {str(p.relative_to(PACKAGE_DIR)) for p in fingerprint.stage_sources(stage)}
             for stage in fingerprint.STAGES}
    assert {"engine/forces.py", "run/shear.py", "cli/runs.py", "data/contract.py"} <= names["run"]
    assert not any(n.startswith(("analysis/", "campaign/")) for n in names["run"])
    assert {"analysis/precision.py", "analysis/point.py", "run/shear.py",
            "cli/runs.py"} <= names["precision"]
    assert "cli/precision.py" not in names["run"]
    assert {"analysis/point.py", "campaign/summary.py", "cli/analysis.py"} <= names["analysis"]
    assert not names["analysis"] & {"engine/forces.py", "campaign/figures.py", "cli/runs.py"}
    assert "campaign/figures.py" in names["figures"]
    assert not any(n.startswith("run/") for n in names["figures"])
    assert "cli/figures.py" not in names["analysis"] | names["run"]


def test_engine_fingerprint_keys_the_numba_cache():
    import os

    from sph.engine.cache import engine_fingerprint
    assert fingerprint.stage_fingerprint("engine") == engine_fingerprint()
    if "sph-viscosity" in os.environ.get("NUMBA_CACHE_DIR", ""):
        assert engine_fingerprint()[:16] in os.environ["NUMBA_CACHE_DIR"]


def test_every_import_in_a_function_counts(tmp_path):
    """An import inside a function (a command's lazy import) is part of the stage, and
    relative imports resolve against the module's package."""
    path = tmp_path / "lazy.py"
    path.write_text("import numpy\n\ndef f():\n    from ..analysis import point\n"
                    "    from .runs import register\n")
    assert fingerprint._imported("sph.cli.lazy", path) == {
        "sph.analysis", "sph.analysis.point", "sph.cli.runs"}


def test_the_schema_defaults_are_the_functions_defaults():
    """A default is stated once in the code (the keyword of the function that uses it;
    the CLI reads it from there) and the config schema must say the same."""
    import yaml

    from sph.analysis.point import analyse_run
    from sph.cli import default_of
    from sph.run.relax import relax
    from sph.run.shear import shear
    from sph.run.wave import shear_wave

    schema = yaml.safe_load((PACKAGE_DIR.parent / "workflow/schemas/config.schema.yaml").read_text())
    pairs = [("relax", "eta0", relax, "eta0"), ("relax", "max_steps", relax, "max_steps"),
             ("shear", "sample_every", shear, "sample_every"),
             ("shear", "accel_every", shear, "accel_every"),
             ("shear", "check_every", shear, "check_every"),
             ("wave", "decay_times", shear_wave, "decay_times"),
             ("wave", "max_steps", shear_wave, "max_steps"),
             ("analysis", "pdf_bins", analyse_run, "bins"),
             ("analysis", "pdf_span", analyse_run, "span")]
    for section, key, function, keyword in pairs:
        stated = schema["properties"][section]["properties"][key]["default"]
        assert stated == default_of(function, keyword), (section, key)


def test_the_schema_bounds_are_the_engines_bounds():
    """Bounds stated in the code and in the config schema agree: a config the schema
    accepts is not refused later in a job."""
    import yaml

    from sph.analysis.point import MAX_PDF_BINS, MIN_PDF_BINS, MIN_PDF_SPAN
    from sph.engine.kernel import DIMENSIONS
    from sph.run.params import Params

    schema = yaml.safe_load((PACKAGE_DIR.parent / "workflow/schemas/config.schema.yaml").read_text())
    analysis = schema["properties"]["analysis"]["properties"]
    assert analysis["pdf_bins"]["minimum"] == MIN_PDF_BINS
    assert analysis["pdf_bins"]["maximum"] == MAX_PDF_BINS
    assert analysis["pdf_span"]["minimum"] == MIN_PDF_SPAN
    dimension = schema["properties"]["model"]["properties"]["dimension"]
    assert dimension["enum"] == list(DIMENSIONS) and dimension["default"] == Params().dimension
