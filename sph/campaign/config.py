"""Campaign configuration: every check of a config before any job starts, the rules a
JSON schema cannot state, and schema errors in plain words (key, value, what is allowed).

The Snakefile and the tests call :func:`check_campaign` (on the config Snakemake merged)
and :func:`load_campaign` (on files, as Snakemake merges them): one sequence of checks.
"""

import itertools
import math
import re

import yaml

from ..analysis.point import pdf_settings
from ..data.contract import format_value
from ..errors import ConfigError, ParameterError
from ..run.params import Params
from ..run.relax import relaxation_settings
from ..run.shear import schedule, stress_interval

#: the keys of shear: that set a run's schedule besides its steps
SCHEDULE_KEYS = ("sample_every", "accel_every", "check_every")


def _key_path(path) -> str:
    text = ""
    for part in path:
        text += f"[{part}]" if isinstance(part, int) else (f".{part}" if text else str(part))
    return text or "(top level)"


def _allowed(error) -> str:
    """What the schema allows, in words, for a jsonschema ValidationError."""
    kind, limit = error.validator, error.validator_value
    if kind == "type":
        names = {"number": "a number", "integer": "an integer", "string": "a string",
                 "boolean": "true or false", "array": "a list", "object": "a mapping of keys"}
        text = " or ".join(names.get(t, t) for t in ([limit] if isinstance(limit, str) else limit))
        if isinstance(error.instance, str) and limit in ("number", "integer"):
            if re.fullmatch(r"\s*[+-]?\d+[eE][+-]?\d+\s*", error.instance):
                text += " (YAML reads 1e-5 as text: write 1.0e-5)"
            elif re.fullmatch(r"\s*[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?\s*", error.instance):
                text += " (a quoted number is text in YAML: remove the quotes)"
        return text
    words = {"minimum": f">= {limit}", "maximum": f"<= {limit}",
             "exclusiveMinimum": f"> {limit}", "exclusiveMaximum": f"< {limit}",
             "minItems": f"a list of at least {limit} entr{'y' if limit == 1 else 'ies'}",
             "maxItems": f"a list of at most {limit} entries",
             "uniqueItems": "a list without repeated entries",
             "pattern": f"text matching {limit}", "enum": f"one of {limit}"}
    return words.get(kind, error.message)


class _DuplicateKey(Exception):
    """A mapping of a YAML file has a key twice: (key, first line, second line)."""


class _UniqueKeyLoader(yaml.SafeLoader):
    """YAML's safe loader, but a mapping may not hold a key twice (YAML's own loaders
    keep the last, so that a second ``shear:`` block silently replaces the first)."""

    def construct_mapping(self, node, deep=False):
        seen = {}
        for key_node, _ in node.value:
            key = self.construct_object(key_node, deep=deep)
            line = key_node.start_mark.line + 1
            if key in seen:
                raise _DuplicateKey(key, seen[key], line)
            seen[key] = line
        return super().construct_mapping(node, deep=deep)


def refuse_duplicate_keys(path) -> None:
    """Raise :class:`ConfigError` if a mapping of the config file ``path`` holds a key
    twice, naming the key and both lines."""
    try:
        with open(path, encoding="utf-8") as f:
            yaml.load(f, Loader=_UniqueKeyLoader)
    except _DuplicateKey as err:
        key, first, second = err.args
        raise ConfigError(f"config error: {path}: the key {key!r} is given twice, at lines "
                          f"{first} and {second} (the second would replace the first): "
                          "keep one") from None
    except yaml.YAMLError:
        return  # not YAML: Snakemake's own loader says so


def config_error_message(error) -> str:
    """Plain-words message for a failed schema validation: key, value, what is allowed.

    ``error`` is a jsonschema ValidationError or an exception raised while
    handling one (snakemake.utils.validate wraps it in a WorkflowError).
    """
    seen = error
    while seen is not None and not hasattr(seen, "validator"):
        seen = seen.__cause__ or seen.__context__
    if seen is None:
        return f"config error: {error}"
    error = seen
    where = _key_path(error.absolute_path)
    if error.validator == "additionalProperties":
        allowed = sorted(error.schema.get("properties", {}))
        unknown = sorted(set(error.instance) - set(allowed))
        prefix = "" if where == "(top level)" else where + "."
        return (f"config error: unknown key {', '.join(prefix + str(k) for k in unknown)}"
                f" = {', '.join(repr(error.instance[k]) for k in unknown)}: the keys allowed"
                f"{' under ' + where if prefix else ''} are {', '.join(allowed)}")
    if error.validator == "required":
        return f"config error: {where}: {error.message} (keys needed: {', '.join(error.validator_value)})"
    about = error.schema.get("description")
    return (f"config error: {where} = {error.instance!r} is not allowed: it must be "
            f"{_allowed(error)}" + (f" ({about})" if about else ""))


def normalise_numbers(config: dict, schema: dict) -> None:
    """Refuse a non-finite number anywhere in ``config`` (bounds in a schema let inf and
    nan through), and turn an integral float where ``schema`` wants an integer (steps:
    2000.0) into an int, in place, so that no job gets "2000.0" for a step count."""
    def walk(value, schema, path):
        if isinstance(value, float) and not math.isfinite(value):
            raise ConfigError(f"config error: {_key_path(path)} = {value!r} is not allowed: "
                              "it must be a finite number")
        kind = schema.get("type")
        wants_integer = kind == "integer" or isinstance(kind, list) and "integer" in kind
        if wants_integer and isinstance(value, float) and value.is_integer():
            return int(value)
        if isinstance(value, dict):
            properties = schema.get("properties", {})
            for key in value:
                value[key] = walk(value[key], properties.get(key, {}), path + (key,))
        elif isinstance(value, list):
            value[:] = [walk(v, schema.get("items", {}), path + (i,)) for i, v in enumerate(value)]
        return value

    walk(config, schema, ())


#: grid lists whose values name files and wildcards (format_value), and the Params field
#: that bounds them
_GRIDS = (("mach", "mach"), ("eta0", "eta0"), ("wave.mach", "mach"), ("wave.eta0", "eta0"),
          ("resolution.kappa", None), ("resolution.mach", "mach"), ("resolution.eta0", "eta0"),
          ("size.n_side", "n_side"), ("size.mach", "mach"), ("size.eta0", "eta0"),
          ("schemes.mach", "mach"), ("schemes.eta0", "eta0"))


def _check_grids(config: dict) -> None:
    """Each grid value within what the engine runs, and no two values of a grid with the
    same text in file names (format_value keeps 6 significant digits)."""
    for key, field in _GRIDS:
        values = config
        for part in key.split("."):
            values = values[part]
        seen = {}
        for i, value in enumerate(values):
            if field is not None:
                try:
                    Params(**{field: value if field == "n_side" else float(value)})
                except ParameterError as err:
                    raise ConfigError(f"config error: {key}[{i}]: {err}") from None
            text = format_value(value)
            if text in seen and values[seen[text]] != value:
                raise ConfigError(
                    f"config error: {key}[{i}] = {value!r} is not allowed next to "
                    f"{key}[{seen[text]}] = {values[seen[text]]!r}: both are {text!r} in file "
                    "names and wildcards (6 significant digits); make them differ there")
            seen.setdefault(text, i)


def _in_grid(value, grid) -> bool:
    return any(math.isclose(value, g, rel_tol=1e-9) for g in grid)


def steps_at(config: dict, factor: float) -> int:
    """Steps of a shear run at dt times ``factor``: ``shear.steps`` at the reference dt;
    ``timestep_check.steps`` (or ``shear.steps``) for the time-step check's run, which
    continues from the end of the one at dt."""
    if float(factor) == 1.0:
        return config["shear"]["steps"]
    return config["timestep_check"].get("steps") or config["shear"]["steps"]


def check_config(config: dict) -> None:
    """Rules a schema cannot state; raises :class:`ConfigError` naming the key."""
    _check_grids(config)
    shear = config["shear"]
    for key, steps in (("shear.steps", shear["steps"]),
                       ("timestep_check.steps", config["timestep_check"].get("steps"))):
        if steps is None:
            continue
        try:  # the schedule as sph shear checks it
            schedule(steps, shear["sample_every"], shear["accel_every"], 0, shear["check_every"],
                     None, names={"steps": key, **{k: f"shear.{k}" for k in SCHEDULE_KEYS}})
        except ParameterError as err:
            raise ConfigError(f"config error: {err}") from None
        if steps // shear["sample_every"] < 20:
            raise ConfigError(f"config error: {key} = {steps} is not allowed: it must give at "
                              f"least 20 records of shear.sample_every = {shear['sample_every']}"
                              " steps (transient cut and error bars need them)")
        if steps // shear["accel_every"] < 2:
            raise ConfigError(f"config error: shear.accel_every = {shear['accel_every']} is not "
                              f"allowed: it must be at most half of {key} = {steps}")
    try:
        stress_interval(shear["stress_every"], shear["sample_every"],
                        names={k: f"shear.{k}" for k in ("stress_every", "sample_every")})
    except ParameterError as err:
        raise ConfigError(f"config error: {err}") from None
    check = config["timestep_check"]
    if format_value(check["dt_factor"]) == format_value(1.0):
        raise ConfigError(f"config error: timestep_check.dt_factor = {check['dt_factor']!r} is "
                          "not allowed: it is '1' in file names and wildcards (6 significant "
                          "digits), the reference dt's; make it at most 0.99999")
    cap = steps_at(config, check["dt_factor"])
    if check["sequential"] and check.get("min_steps") is not None and check["min_steps"] >= cap:
        raise ConfigError(f"config error: timestep_check.min_steps = {check['min_steps']} is "
                          f"not allowed: it must be below the repeat's {cap} steps (its cap)")
    for section in ("snapshots", "replicas"):
        seen = {}
        for i, point in enumerate(config[section]["points"]):
            for key, grid in (("mach", config["mach"]), ("eta0", config["eta0"])):
                if not _in_grid(point[key], grid):
                    raise ConfigError(f"config error: {section}.points[{i}].{key} = "
                                      f"{point[key]!r} is not allowed: it must be one of the "
                                      f"grid's {key} {grid}")
            name = (format_value(point["mach"]), format_value(point["eta0"]))
            if name in seen:
                raise ConfigError(f"config error: {section}.points[{i}] = {point!r} is not "
                                  f"allowed: it is {section}.points[{seen[name]}] again; "
                                  "list each point once")
            seen[name] = i
    model, study, size = config["model"], config["resolution"], config["size"]
    if model["dimension"] == 3:
        for key, values, why in (("snapshots.points", config["snapshots"]["points"],
                                  "the field snapshots are maps of the 2D flow"),
                                 ("wave.eta0", config["wave"]["eta0"],
                                  "the shear wave is measured in 2D only")):
            if values:
                raise ConfigError(f"config error: {key} = {values!r} is not allowed with "
                                  f"model.dimension = 3: {why}; give []")
    own = [{name: model[name] for name in ("kernel", "viscous_force", "density")}]
    for key, n_sides, kappas, machs, schemes in (
            ("model", [model["n_side"]], [model["kappa"]], config["mach"], own),
            ("resolution", [model["n_side"]], study["kappa"], study["mach"], own),
            ("size", size["n_side"], [model["kappa"]], size["mach"], own),
            ("schemes", [model["n_side"]], [model["kappa"]], config["schemes"]["mach"],
             config["schemes"]["models"])):
        for n_side, kappa, mach, scheme in itertools.product(n_sides, kappas, machs, schemes):
            try:
                params = Params(n_side=int(n_side), kappa=float(kappa), **scheme,
                                gamma=float(model["gamma"]), mach=float(mach),
                                dimension=model["dimension"])
            except ParameterError as err:
                raise ConfigError(f"config error: {key}: {err}") from None
            try:  # the relaxation this model runs, checked as sph relax checks it
                relaxation_settings(params, eta0=float(config["relax"]["eta0"]),
                                    max_steps=config["relax"]["max_steps"])
            except ParameterError as err:
                raise ConfigError(f"config error: relax (for {key} at n_side {n_side}, kappa "
                                  f"{kappa:g}, Ma {mach:g}): {err}") from None
    try:  # the PDF as sph analyse checks it
        pdf_settings(config["analysis"]["pdf_bins"], config["analysis"]["pdf_span"],
                     names={"bins": "analysis.pdf_bins", "span": "analysis.pdf_span"})
    except ParameterError as err:
        raise ConfigError(f"config error: {err}") from None
    for i, mach in enumerate(config["wave"]["mach"]):
        if not _in_grid(mach, config["mach"]):
            raise ConfigError(f"config error: wave.mach[{i}] = {mach!r} is not allowed: it must "
                              f"be one of mach {config['mach']} (the wave starts from its prerun)")
    figures = config["figures"]
    if not _in_grid(figures["pdf_mach"], config["mach"]):
        raise ConfigError(f"config error: figures.pdf_mach = {figures['pdf_mach']!r} is not "
                          f"allowed: it must be one of mach {config['mach']}")
    for i, value in enumerate(figures["pdf_eta0"]):
        if not _in_grid(value, config["eta0"]):
            raise ConfigError(f"config error: figures.pdf_eta0[{i}] = {value!r} is not allowed: "
                              f"it must be one of eta0 {config['eta0']}")


def check_campaign(config: dict, configfiles, schema_path) -> None:
    """Every check of a campaign's config, in the order a user meets them: no key twice in
    any of ``configfiles``, the schema (which also fills its defaults into ``config``, in
    place), finite numbers and integral floats as ints, then :func:`check_config`.
    Raises :class:`ConfigError` naming the key and value. Needs Snakemake (the workflow
    extra), whose validator fills the defaults as the workflow's own does."""
    from snakemake.exceptions import WorkflowError
    from snakemake.utils import validate

    for path in configfiles:
        refuse_duplicate_keys(path)
    try:
        try:
            validate(config, schema=str(schema_path))
        except WorkflowError as err:
            raise ConfigError(config_error_message(err)) from None
        with open(schema_path, encoding="utf-8") as schema:
            normalise_numbers(config, yaml.safe_load(schema))
        check_config(config)
    except ConfigError as err:
        raise ConfigError(_say_if_default(str(err), configfiles)) from None


def _given(key: str, configfiles) -> bool:
    """Whether any of ``configfiles`` after the first (the workflow's default) sets the key
    path ``key`` (``figures.pdf_eta0[0]``: figures, then pdf_eta0, then its first entry)."""
    parts = [int(p[1:-1]) if p.startswith("[") else p
             for p in re.findall(r"[^.\[\]]+|\[\d+\]", key)]
    for path in list(configfiles)[1:]:
        with open(path, encoding="utf-8") as f:
            node = yaml.safe_load(f) or {}
        for part in parts:
            inside = (isinstance(node, dict) and part in node if isinstance(part, str) else
                      isinstance(node, list) and part < len(node))
            if not inside:
                break
            node = node[part]
        else:
            return True
    return False


def _say_if_default(message: str, configfiles) -> str:
    """``message``, saying so when the key it names is one the user's configs never set: a
    default of the workflow's config that does not fit the user's grid."""
    found = re.match(r"config error: ([A-Za-z_][\w.\[\]]*)", message)
    configfiles = list(configfiles)
    if found is None or len(configfiles) < 2 or _given(found.group(1), configfiles):
        return message
    key = found.group(1).split("[")[0]
    return (f"{message} (the value is the default of {configfiles[0]}, which your config does "
            f"not set: set {key} in it)")


def load_campaign(configfiles, schema_path) -> dict:
    """The checked config of ``configfiles`` merged as Snakemake merges them (each file
    updates the ones before it, key by key): the workflow's default first, then the
    ``--configfile``s."""
    from snakemake.utils import update_config

    config = {}
    for path in configfiles:
        with open(path, encoding="utf-8") as f:
            update_config(config, yaml.safe_load(f) or {})
    check_campaign(config, configfiles, schema_path)
    return config
