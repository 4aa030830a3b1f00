# Set-up and entry points. A fresh machine needs only Python >= 3.11, pip, gcc and make.
PYTHON ?= python3
VENV ?= .venv
BIN := $(VENV)/bin
CORES ?= 2

.PHONY: setup check test campaign quick quick-3d studies bench clean

$(BIN)/.installed: pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e ".[test]"
	touch $@

setup: $(BIN)/.installed

check: setup  ## every unit test of every layer, in-process (under 2 minutes on a warm numba cache)
	$(BIN)/python -m pytest -m "not slow and not workflow and not slurm and not lammps"

test: setup  ## the whole test suite, as CI runs it: the smoke workflow end to end, SLURM, LAMMPS
	$(BIN)/python -m pytest

campaign: setup  ## the paper's campaign (config/config.yaml): Figs. 1-4 and the report
	$(BIN)/snakemake --cores $(CORES)
	$(BIN)/snakemake --cores $(CORES) --report reports/report.html

quick: setup  ## the same grid and figures from short runs (a quick look)
	$(BIN)/snakemake --cores $(CORES) --configfile config/quick.yaml
	$(BIN)/snakemake --cores $(CORES) --configfile config/quick.yaml --report reports/quick.html

quick-3d: setup  ## the quick look's sweep in 3D (config/3d-quick.yaml, docs/3d.md)
	$(BIN)/snakemake --cores $(CORES) --configfile config/3d-quick.yaml
	$(BIN)/snakemake --cores $(CORES) --configfile config/3d-quick.yaml --report reports/3d-quick.html

studies: setup  ## beyond the paper, each its own campaign: kappa, N, replicas, schemes
	for study in kappa size replicas schemes; do \
	  $(BIN)/snakemake --cores $(CORES) --configfile config/$$study.yaml && \
	  $(BIN)/snakemake --cores $(CORES) --configfile config/$$study.yaml --report reports/$$study.html || exit 1; \
	done

bench: setup  ## engine speed for N = 32^2 ... 256^2
	$(BIN)/python -m sph.bench

clean:
	rm -rf $(VENV) .snakemake results reports
