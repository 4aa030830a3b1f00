"""SPH shear-viscosity campaign after Ellero, Espanol & Adams, PRE 82, 046702 (2010).

    snakemake --cores 2                                   # the paper's campaign (config/config.yaml)
    snakemake --cores 2 --configfile config/quick.yaml    # the same grid, short runs (~5 min)
    snakemake --cores 2 --configfile config/smoke.yaml    # CI smoke test (1-3 min)
    snakemake --report reports/report.html [--configfile ...]

The config says what to compute and is checked against
workflow/schemas/config.schema.yaml before any job starts.
"""

import os
import sys

from snakemake.utils import min_version

from sph.campaign.config import check_campaign
from sph.errors import ConfigError

min_version("9.17")  # 9.10-9.16 run more jobs than --cores (pyproject.toml)


configfile: "config/config.yaml"


SCHEMA = "workflow/schemas/config.schema.yaml"
# no key twice, the schema (which fills the defaults), finite numbers, and the rules a
# schema cannot state (points in the grid, multiples): sph.campaign.config. A refusal is
# one line and exit code 2, as the sph commands give for bad input.
try:
    check_campaign(config, workflow.configfiles, os.path.join(workflow.basedir, SCHEMA))
except ConfigError as err:
    print(err, file=sys.stderr)
    sys.exit(2)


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
