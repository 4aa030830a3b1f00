"""SPH shear-viscosity campaign after Ellero, Espanol & Adams, PRE 82, 046702 (2010).

    snakemake --cores 2                                   # the paper's campaign (config/config.yaml)
    snakemake --cores 2 --configfile config/quick.yaml    # the same grid, short runs (~40 min)
    snakemake --cores 2 --configfile config/smoke.yaml    # CI smoke test (1-3 min)
    snakemake --report reports/report.html [--configfile ...]

The config says what to compute and is checked against
workflow/schemas/config.schema.yaml before any job starts.
"""

import os

import yaml
from snakemake.exceptions import WorkflowError
from snakemake.utils import min_version, validate

from sph.campaign.config import (check_config, config_error_message, normalise_numbers,
                                 refuse_duplicate_keys)
from sph.errors import ConfigError

min_version("9.17")  # 9.10-9.16 run more jobs than --cores (pyproject.toml)


configfile: "config/config.yaml"


SCHEMA = "workflow/schemas/config.schema.yaml"
for path in workflow.configfiles:  # the default's and every --configfile
    refuse_duplicate_keys(path)
try:
    validate(config, schema=SCHEMA)  # also fills the defaults
except WorkflowError as err:
    raise ConfigError(config_error_message(err)) from None
with open(os.path.join(workflow.basedir, SCHEMA)) as schema:
    normalise_numbers(config, yaml.safe_load(schema))  # inf, nan; 2000.0 where an int is meant
check_config(config)  # the rules a schema cannot state (points in the grid, multiples)


include: "workflow/rules/common.smk"
include: "workflow/rules/relax.smk"
include: "workflow/rules/shear.smk"
include: "workflow/rules/timestep_check.smk"
include: "workflow/rules/aggregate.smk"
include: "workflow/rules/figures.smk"
include: "workflow/rules/wave.smk"
include: "workflow/rules/studies.smk"


report: "workflow/report/workflow.rst"


rule all:
    input:
        summary=SUMMARY,
        timestep=TIMESTEP_TABLE,
        figures=ALL_FIGURES,
        findings=FINDINGS,
        cost=COST,
    default_target: True
