"""The campaign config's refusals, in-process: the checks the Snakefile runs before any
job (sph.campaign.config.check_campaign), on the files as Snakemake merges them.

Each bad config is a row: its text on top of config/smoke.yaml, and the words the
one-line refusal must hold (the key, and the value where it has one).
"""

from pathlib import Path

import pytest

from sph.errors import ConfigError

pytest.importorskip("snakemake")  # its validator fills the schema's defaults

from sph.campaign.config import load_campaign  # noqa: E402

REPO = Path(__file__).resolve().parents[1]
SCHEMA = REPO / "workflow/schemas/config.schema.yaml"
DEFAULT = REPO / "config/config.yaml"

BAD_CONFIGS = {
    "unknown key": ("etta0: [0.1]\n", "etta0"),
    "unknown nested key": ("model: {nside: 32}\n", "model.nside"),
    "wrong type": ("model: {n_side: 3.5}\n", "model.n_side"),
    "text for a number": ("eta0: [1e-5]\n", "eta0[0]"),
    "eta0 <= 0": ("eta0: [0.1, -1.0e-3]\n", "eta0[1]"),
    "empty grid": ("eta0: []\n", "eta0"),
    "not in grid": ("figures: {pdf_eta0: [5.0e-5]}\n", "figures.pdf_eta0[0]"),
    "key moved to analysis": ("figures: {pdf_bins: 81}\n", "figures.pdf_bins"),
    "title of two lines": ('title: "x\\n.. raw:: html"\n', "title"),
    "dt/2 run of no whole number of records": ("timestep_check: {steps: 2010}\n",
                                               "timestep_check.steps = 2010"),
    "infinite eta0": ("eta0: [.inf]\n", "eta0[0] = inf"),
    "nan eta0": ("eta0: [1.0e-2, .nan]\n", "eta0[1] = nan"),
    "nan in a section": ("analysis: {pdf_span: .nan}\n", "analysis.pdf_span = nan"),
    "values that share a file name": ("eta0: [1.0e-2, 1.0000001e-2]\n", "eta0[1]"),
    "wave values that share a file name": ("wave: {eta0: [0.1, 0.10000001]}\n", "wave.eta0[1]"),
    "Mach too small": ("mach: [1.0e-300]\n", "mach[0]"),
    "Mach too large": ("mach: [1.0e+300]\n", "mach[0]"),
    "eta0 too large": ("eta0: [1.0e+300]\n", "eta0[0]"),
    "n_side too large": ("model: {n_side: 100000}\n", "n_side = 100000"),
    "dimension not 2 or 3": ("model: {dimension: 4}\n", "model.dimension"),
    "snapshots in 3D": ("model: {dimension: 3, n_side: 8, kappa: 2.0}\nwave: {eta0: []}\n",
                        "snapshots.points = [{'mach': 3.0, 'eta0': 0.0001}"),
    "waves in 3D": ("model: {dimension: 3, n_side: 8, kappa: 2.0}\nsnapshots: {points: []}\n",
                    "wave.eta0 = [0.1, 0.01] is not allowed with model.dimension = 3"),
    "3D n_side too large": ("model: {dimension: 3, n_side: 200}\nsnapshots: {points: []}\n"
                            "wave: {eta0: []}\n", "n_side = 200 is not allowed: n_side <= 161"),
    "quoted number": ('eta0: ["0.1"]\n', "remove the quotes"),
    "not a whole number of steps": ("shear: {steps: 2000.5}\n", "shear.steps"),
    "precision checks not at records": ("shear: {target_stderr: 0.05, check_every: 150}\n",
                                        "shear.check_every = 150"),
    "target precision not a fraction": ("shear: {target_stderr: 1.0}\n", "target_stderr"),
    "stress summed at no whole record": ("shear: {stress_every: 7}\n",
                                         "shear.stress_every = 7 is not allowed: it must divide "
                                         "shear.sample_every = 20"),
    "stress summed at no step": ("shear: {stress_every: 0}\n", "shear.stress_every"),
    "replica point not in the grid": ("replicas: {seeds: [2], points: [{mach: 0.5, eta0: 1.0e-2}]}\n",
                                      "replicas.points[0].mach"),
    "size study n_side too small": ("size: {n_side: [2]}\n", "size.n_side[0]"),
    "size study n_side not whole": ("size: {n_side: [16.5]}\n", "size.n_side[0]"),
    "size study box too small for its kernel": ("size: {n_side: [5]}\n", "size"),
    "scheme study kernel unknown": ("schemes: {models: [{kernel: gauss, viscous_force: morris}]}\n",
                                    "schemes.models[0].kernel = 'gauss'"),
    "scheme study key missing": ("schemes: {models: [{kernel: cubic}]}\n", "schemes.models[0]"),
    "scheme study density unknown": ("schemes: {models: [{kernel: cubic, viscous_force: morris, "
                                     "density: pressure}]}\n",
                                     "schemes.models[0].density = 'pressure'"),
    "model density unknown": ("model: {density: pressure}\n", "density = 'pressure'"),
    "scheme study Mach not finite": ("schemes: {mach: [.inf]}\n", "schemes.mach[0] = inf"),
    "a key twice": ("shear: {steps: 400}\nshear: {sample_every: 20, accel_every: 100}\n",
                    "the key 'shear' is given twice"),
    "repeat tested no earlier than its cap": ("timestep_check: {min_steps: 2000}\n",
                                             "timestep_check.min_steps = 2000"),
    "repeat with no look": ("timestep_check: {looks: 0}\n", "timestep_check.looks"),
    "sequential not a flag": ("timestep_check: {sequential: maybe}\n",
                              "timestep_check.sequential"),
    "repeat factor that is 1 in file names": ("timestep_check: {dt_factor: 0.9999999}\n",
                                              "timestep_check.dt_factor = 0.9999999"),
    "replica point twice": ("replicas: {seeds: [2], points: [{mach: 3.0, eta0: 1.0e-4}, "
                            "{mach: 3.0, eta0: 0.0001}]}\n", "replicas.points[1]"),
    "campaign name too long": (f"campaign: {'c' * 300}\n", "campaign = 'ccc"),
    "title with a NUL": ('title: "a\\0b"\n', "title = 'a\\x00b'"),
    "seed beyond 32 bits": ("seeds: [100000000000000000000]\n", "seeds[0]"),
    "relaxation shorter than its cycle": ("relax: {max_steps: 1}\n", "max_steps = 1"),
    "PDF bins beyond memory": ("analysis: {pdf_bins: 2147483648}\n", "analysis.pdf_bins"),
    "a futility that never waits": ("timestep_check: {futility: 1.0}\n",
                                    "timestep_check.futility"),
    "PDF span below a standard deviation": ("analysis: {pdf_span: 1.0e-300}\n",
                                            "analysis.pdf_span"),
}




@pytest.mark.parametrize("case", sorted(BAD_CONFIGS))
def test_a_bad_config_is_refused_naming_the_key(tmp_path, case):
    """The refusal is one ConfigError whose message says "config error" and names the key."""
    text, key = BAD_CONFIGS[case]
    name = "" if text.startswith("campaign:") else "campaign: smoke\n"
    (tmp_path / "bad.yaml").write_text(name + text)
    with pytest.raises(ConfigError) as refused:
        load_campaign([DEFAULT, REPO / "config/smoke.yaml", tmp_path / "bad.yaml"], SCHEMA)
    message = str(refused.value)
    assert message.startswith("config error") and key in message, message
    assert "\n" not in message


@pytest.mark.parametrize("path", sorted((REPO / "config").glob("*.yaml")), ids=lambda p: p.name)
def test_every_shipped_config_is_accepted(path):
    """The configs the project ships pass every check, their defaults filled in."""
    files = [DEFAULT] if path == DEFAULT else [DEFAULT, path]
    config = load_campaign(files, SCHEMA)
    assert config["eta0"] and config["shear"]["steps"] > 0


def test_a_default_that_does_not_fit_the_grid_is_named_as_the_default(tmp_path):
    """A user's grid without Ma 3 leaves snapshots.points at its default (Ma 3 points): the
    refusal names the key, and says that the value is the default's, which the user never
    wrote; the same value written by the user is refused without a word of defaults."""
    (tmp_path / "mine.yaml").write_text("campaign: mine\nmach: [0.1]\n")
    with pytest.raises(ConfigError) as refused:
        load_campaign([DEFAULT, tmp_path / "mine.yaml"], SCHEMA)
    message = str(refused.value)
    assert message.startswith("config error: snapshots.points[0].mach = 3") and "\n" not in message
    assert "is the default of" in message and "set snapshots.points in it" in message
    (tmp_path / "mine.yaml").write_text("campaign: mine\nmach: [0.1]\n"
                                        "snapshots: {points: [{mach: 3.0, eta0: 1.0e-4}]}\n")
    with pytest.raises(ConfigError) as refused:
        load_campaign([DEFAULT, tmp_path / "mine.yaml"], SCHEMA)
    assert str(refused.value).startswith("config error: snapshots.points[0].mach = 3")
    assert "default" not in str(refused.value)


def test_the_schema_states_the_commands_own_bounds():
    """Where the schema states a bound that a command checks too, it is the command's
    number: the PDF's bins and span (sph analyse), the wave's cap (two records of sph
    wave's default 10 steps), the repeat's futility in [0, 1) (sph
    shear-to-equivalence)."""
    import inspect
    import yaml
    from sph.analysis.point import MAX_PDF_BINS, MIN_PDF_BINS, MIN_PDF_SPAN
    from sph.run.wave import shear_wave
    keys = yaml.safe_load(SCHEMA.read_text())["properties"]
    pdf = keys["analysis"]["properties"]
    assert (pdf["pdf_bins"]["minimum"], pdf["pdf_bins"]["maximum"]) == (MIN_PDF_BINS,
                                                                        MAX_PDF_BINS)
    assert pdf["pdf_span"]["minimum"] == MIN_PDF_SPAN
    every = inspect.signature(shear_wave).parameters["sample_every"].default
    assert keys["wave"]["properties"]["max_steps"]["minimum"] == 2 * every
    futility = keys["timestep_check"]["properties"]["futility"]
    assert (futility["minimum"], futility["exclusiveMaximum"]) == (0, 1)
