"""The registries: the point file's variables (sph.data.variables) and the model's parameters
(sph.run.params), against what the analysis writes, the summary combines, the gates read,
the config schema states and the command line offers."""

import argparse
import dataclasses
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
import yaml

from sph.analysis.gates import reasons
from sph.analysis.point import analyse_run, measurements, recorded_by_the_run
from sph.campaign.summary import combine_seeds, study_summary, summarize
from sph.campaign.timestep_check import CHECKED, timestep_check
from sph.cli import parser
from sph.data.contract import REQUIRED
from sph.data.netcdf import read_dataset, write_dataset
from sph.data.variables import (EXTRA_DIMS, MEAN, PER_RUN, POINT, REDUCTIONS, REPLICA_SPREAD,
                                SHEAR, SUMMARY_ONLY, VISCOSITIES, Variable, describe_summary,
                                point_dataset, required)
from sph.run.params import BOUNDS, CHOICES, Bounds, Params, field_type

from .test_campaign import fake_series

SCHEMA = Path(__file__).parent.parent / "workflow/schemas/config.schema.yaml"


@pytest.fixture(scope="module")
def campaign():
    """Points of two seeds at dt and dt/2 of one (mach, eta0), their check and summary."""
    runs = [analyse_run(fake_series((0.01, 0.02, 0.03), seed=10 * seed + k, dt_factor=factor))
            .assign_coords(seed=[seed])
            for seed in (1, 2) for k, factor in enumerate((1.0, 0.5))]
    points = xr.combine_by_coords(runs, combine_attrs="drop_conflicts")
    check = timestep_check(points, dt_factor=0.5)
    return runs, points, check, summarize(points, check, {})


def test_every_point_variable_is_written_described_and_reduced(campaign, tmp_path):
    """The analysis of a synthetic series writes exactly the registry's variables, with
    its dims, dtypes and long names, those of stage shear from the series' attributes; a
    reader finds its required ones; the summary has each combined (or per run), and
    nothing the registries do not declare."""
    runs, points, check, summary = campaign
    point = runs[0]
    assert list(point.data_vars) == [name for v in POINT for name in v.names]
    assert set(recorded_by_the_run(fake_series((0.01, 0.02, 0.03)).attrs)) == {
        name for v in POINT if v.stage == SHEAR for name in v.names}
    for variable in POINT:
        assert variable.across_seeds in REDUCTIONS and variable.dim in (None, *EXTRA_DIMS)
        for name, attrs in variable.attributes().items():
            assert point[name].dims == variable.dims and point[name].dtype == variable.dtype
            assert point[name].attrs.keys() == attrs.keys(), name
        if variable.across_seeds == PER_RUN:
            assert variable.dim is None and variable.in_summary not in summary, variable.name
        else:
            assert all(variable.in_summary + name.removeprefix(variable.name) in summary
                       for name in variable.names), variable.name
        if variable.dim is None:
            assert f"run_{variable.name}" in summary
    assert REQUIRED["point"] == required()
    read_dataset(write_dataset(point, tmp_path / "point.nc"), kind="point")
    declared = {name for v in POINT if v.across_seeds != PER_RUN
                for name in v.summary_attributes()}
    declared |= {f"run_{name}" for name in point.data_vars}
    declared |= set(SUMMARY_ONLY) | {q + s for q in VISCOSITIES for s in REPLICA_SPREAD}
    assert {name for name in summary.data_vars if not name.startswith("timestep_")} <= declared


def test_a_new_variable_is_one_registry_entry_and_its_computation(campaign):
    """A throwaway entry in a copy of the registry: the writer refuses a point without
    its value and with an unregistered one, and with it the point, its attributes, the
    required variables and the summary's reduction all take it up."""
    runs, points, _, _ = campaign
    entry = Variable("throwaway", "a quantity of this test [length]", required=True,
                     across_seeds=MEAN, summary_long_name="a quantity of this test, mean")
    extended = (*POINT, entry)
    series = fake_series((0.01, 0.02, 0.03))
    values = measurements(series, 81, 10.0)
    with pytest.raises(ValueError, match="registered but not computed: \\['throwaway'\\]"):
        point_dataset(values, runs[0].coords, extended)
    with pytest.raises(ValueError, match="not in the registry: \\['throwaway'\\]"):
        point_dataset(values | {"throwaway": 2.0}, runs[0].coords)
    point = point_dataset(values | {"throwaway": 2.0}, runs[0].coords, extended)
    assert point["throwaway"].attrs == {"long_name": "a quantity of this test [length]"}
    assert point["throwaway"].dims == ("mach", "eta0", "dt_factor", "seed")
    assert "throwaway" in required(extended) and "throwaway" not in required()
    combined = combine_seeds(points.assign(throwaway=points["eta_kin"] * 0 + 2.0), extended)
    describe_summary(combined, extended)
    assert float(combined["throwaway"].squeeze()) == 2.0
    assert combined["throwaway"].attrs["long_name"] == "a quantity of this test, mean"


def test_the_gates_find_every_flag_they_read(campaign):
    """Every flag a gate reads (sph.analysis.gates) is in the summary, and all but the
    time-step check in a study summary: none is missing for any checked quantity."""
    runs, _, _, summary = campaign
    study = study_summary([runs[0]], "kappa", {})
    missing = ("no blow-up", "no stationarity", "no plateau flag", "no energy-balance")
    for quantity in (*CHECKED, "accel_pdf", "kinetic_energy_rate"):
        for dataset in (summary.isel(mach=0, eta0=0), study.isel(kappa=0, mach=0, eta0=0)):
            found = [r.what for r in reasons(dataset, quantity)]
            assert not [w for w in found if w.startswith(missing)], (quantity, found)
        assert not [r for r in reasons(summary.isel(mach=0, eta0=0), quantity)
                    if r.what.startswith("no time-step check")], quantity


def _schema_fields(schema: dict, path: str = ""):
    """(key path, Params field, schema of its values) of every schema key naming a field."""
    for key, value in schema.get("properties", {}).items():
        where = f"{path}.{key}" if path else key
        field = {"seeds": "seed"}.get(key, key)
        values = value.get("items", value) if value.get("type") == "array" else value
        if field in {f.name for f in dataclasses.fields(Params)}:
            yield where, field, values
        yield from _schema_fields(values, where)


def _never_stricter(values: dict, bounds) -> bool:
    """Whether the schema's bounds allow every value that ``bounds`` allows."""
    low, high = bounds.low, bounds.high
    return all((
        "minimum" not in values or low is not None and low >= values["minimum"],
        "exclusiveMinimum" not in values or low is not None and (
            low > values["exclusiveMinimum"]
            or low == values["exclusiveMinimum"] and not bounds.low_allowed),
        "maximum" not in values or high is not None and high <= values["maximum"],
        "exclusiveMaximum" not in values or high is not None and high < values["exclusiveMaximum"]))


def test_the_schema_states_the_params_choices_types_and_bounds():
    """Every schema key that names a Params field (the model, the seeds, the grids, the
    studies) has the field's type and default, its choices as its enum, and no bound
    stricter than the field's (config.check_config applies Params to the rest)."""
    schema = yaml.safe_load(SCHEMA.read_text())
    found = list(_schema_fields(schema))
    assert {field for _, field, _ in found} >= {"n_side", "kappa", "kernel", "viscous_force",
                                                "density", "gamma", "mach", "eta0", "seed"}
    words = {int: "integer", float: "number", str: "string"}
    for where, field, values in found:
        assert values["type"] == words[field_type(field)], where
        if field in CHOICES:
            assert values["enum"] == list(CHOICES[field]), where
        if where.startswith("model."):
            assert values["default"] == getattr(Params(), field), where
        assert _never_stricter(values, BOUNDS.get(field, Bounds())), where


def test_the_command_line_offers_the_params_fields_choices_and_defaults():
    """The model options of sph relax parse to the fields' types with their defaults,
    name every choice in their help, and build a Params of each choice."""
    commands = next(a for a in parser(["relax"])._actions
                    if isinstance(a, argparse._SubParsersAction))
    relax = commands.choices["relax"]
    fields = {f.name for f in dataclasses.fields(Params)}
    options = {a.dest: a for a in relax._actions if a.dest in fields}
    assert set(options) >= {"n_side", "kappa", "kernel", "viscous_force", "density", "seed"}
    for name, action in options.items():
        assert action.type is field_type(name), name
        assert name == "mach" or action.default == getattr(Params(), name), name
    for name, allowed in CHOICES.items():
        if name in options:
            assert all(choice in options[name].help for choice in allowed), name
            for choice in allowed:
                args = relax.parse_args(["--mach", "0.1", "--out", "x.nc",
                                         f"--{name.replace('_', '-')}", choice])
                assert getattr(Params(**{name: getattr(args, name)}), name) == choice
