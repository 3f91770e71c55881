# The two commands of the README: `make run` (main job on the built-in stations) and `make test`.
# Both create the virtual environment first, with the exact versions of requirements.lock
# (pyproject.toml declares the compatible ranges); only python3 (3.11 to 3.13) is needed.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
CORES ?= 2

.PHONY: venv run paper electrical line sequence cell ur10 test lint report lock clean

venv: $(VENV)/.installed

$(VENV)/.installed: pyproject.toml requirements.lock
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install -q --upgrade pip
	$(BIN)/python -m pip install -q -c requirements.lock -e ".[test]"
	touch $@

run: venv
	$(BIN)/snakemake --cores $(CORES)
	$(BIN)/snakemake --report results/report.html

paper: venv
	$(BIN)/snakemake --cores $(CORES) --configfile config/paper/config.yaml
	$(BIN)/snakemake --report results/paper_report.html --configfile config/paper/config.yaml

electrical: venv
	$(BIN)/snakemake --cores $(CORES) --configfile config/electrical/config.yaml
	$(BIN)/snakemake --report results/electrical_report.html --configfile config/electrical/config.yaml

line: venv
	$(BIN)/snakemake --cores $(CORES) --configfile config/line/config.yaml
	$(BIN)/snakemake --report results/lines/report.html --configfile config/line/config.yaml

sequence: venv
	$(BIN)/snakemake --cores $(CORES) --configfile config/sequence/config.yaml
	$(BIN)/snakemake --report results/sequence_report.html --configfile config/sequence/config.yaml

cell: venv
	$(BIN)/snakemake --cores $(CORES) --configfile config/cell/config.yaml
	$(BIN)/snakemake --report results/cell_report.html --configfile config/cell/config.yaml

ur10: venv
	$(BIN)/snakemake --cores $(CORES) --configfile config/ur10/config.yaml
	$(BIN)/snakemake --report results/ur10_report.html --configfile config/ur10/config.yaml

test: venv
	$(BIN)/python -m pytest -q --durations=20 tests

lint: venv
	$(BIN)/snakemake --lint
	$(BIN)/lint-imports --no-cache

report: venv
	$(BIN)/snakemake --report results/report.html

# Refresh requirements.lock: the newest versions within pyproject.toml's ranges, resolved in a
# fresh environment of this Python (then run `make test` on every supported Python).
lock:
	rm -rf .lock-venv
	$(PYTHON) -m venv .lock-venv
	.lock-venv/bin/python -m pip install -q -e ".[test]"
	.lock-venv/bin/python -m pip freeze --exclude-editable > requirements.lock
	rm -rf .lock-venv

clean:
	rm -rf results .snakemake report.html
