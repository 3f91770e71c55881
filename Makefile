# The two commands of the README: `make run` (main job on the built-in stations; then results/review.html opens
# on its results, each overlay's target writes its own review page: config review_page) and `make test`.
# Both create the virtual environment first, with the exact versions of requirements.lock
# (pyproject.toml declares the compatible ranges); only python3 (3.11 to 3.13) is needed.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
CORES ?= 2
# The progress line on a terminal (jobs done, elapsed, time left); Snakemake's full log stays in
# .snakemake/log/. Off a terminal (CI, a pipe) the plain log is printed as without it. LOGGER= turns it off.
LOGGER ?= --logger ecomotion
# These targets run Snakemake locally and need no SLURM. Where a SLURM client is installed but no controller
# answers, every `snakemake` command would wait ~9 s for the SLURM executor plugin's `scontrol show config`
# (the help text of its status_command setting, computed when Snakemake loads its plugins); with
# SLURM_CONF=/dev/null scontrol fails at once (docs/performance.md, "A SLURM client without its controller").
# Runs with `--executor slurm` must not set it (profiles/slurm; docs/clusters.md).
SNAKEMAKE := SLURM_CONF=/dev/null $(BIN)/snakemake

.PHONY: venv run paper electrical line sequence cell compare ur10 test docs lint report lock clean

venv: $(VENV)/.installed

$(VENV)/.installed: pyproject.toml requirements.lock
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install -q --upgrade pip
	$(BIN)/python -m pip install -q -c requirements.lock -e ".[test,docs]"
	touch $@

run: venv
	$(SNAKEMAKE) --cores $(CORES) $(LOGGER)
	$(SNAKEMAKE) --report results/report.html
	@echo "review page: results/review.html (the Snakemake report: results/report.html)"

paper: venv
	$(SNAKEMAKE) --cores $(CORES) $(LOGGER) --configfile config/paper/config.yaml
	$(SNAKEMAKE) --report results/paper_report.html --configfile config/paper/config.yaml
	@echo "review page: results/paper_review.html (the Snakemake report: results/paper_report.html)"

electrical: venv
	$(SNAKEMAKE) --cores $(CORES) $(LOGGER) --configfile config/electrical/config.yaml
	$(SNAKEMAKE) --report results/electrical_report.html --configfile config/electrical/config.yaml
	@echo "review page: results/electrical_review.html (the Snakemake report: results/electrical_report.html)"

line: venv
	$(SNAKEMAKE) --cores $(CORES) $(LOGGER) --configfile config/line/config.yaml
	$(SNAKEMAKE) --report results/lines/report.html --configfile config/line/config.yaml
	@echo "review page: results/lines/review.html (the Snakemake report: results/lines/report.html)"

sequence: venv
	$(SNAKEMAKE) --cores $(CORES) $(LOGGER) --configfile config/sequence/config.yaml
	$(SNAKEMAKE) --report results/sequence_report.html --configfile config/sequence/config.yaml
	@echo "review page: results/sequence_review.html (the Snakemake report: results/sequence_report.html)"

cell: venv
	$(SNAKEMAKE) --cores $(CORES) $(LOGGER) --configfile config/cell/config.yaml
	$(SNAKEMAKE) --report results/cell_report.html --configfile config/cell/config.yaml
	@echo "review page: results/cell_review.html (the Snakemake report: results/cell_report.html)"

compare: venv
	$(SNAKEMAKE) --cores $(CORES) $(LOGGER) --configfile config/compare/config.yaml
	$(SNAKEMAKE) --report results/compare_report.html --configfile config/compare/config.yaml
	@echo "review page: results/compare_review.html (the Snakemake report: results/compare_report.html)"

ur10: venv
	$(SNAKEMAKE) --cores $(CORES) $(LOGGER) --configfile config/ur10/config.yaml
	$(SNAKEMAKE) --report results/ur10_report.html --configfile config/ur10/config.yaml
	@echo "review page: results/ur10_review.html (the Snakemake report: results/ur10_report.html)"

# Two pytest-xdist workers (tests/conftest.py: what is grouped on one worker, and in which order they start);
# PYTEST_WORKERS=0 runs the suite in this one process.
PYTEST_WORKERS ?= 2
test: venv
	$(BIN)/python -m pytest -q --durations=20 -n $(PYTEST_WORKERS) --dist loadgroup --no-loadscope-reorder tests

# The documentation site from docs/ (mkdocs.yml), into site/; --strict: any warning (a broken link or
# anchor, a page left out of the nav) fails the build.
docs: venv
	NO_MKDOCS_2_WARNING=1 $(BIN)/mkdocs build --strict --site-dir site

lint: venv
	$(SNAKEMAKE) --lint
	$(BIN)/lint-imports --no-cache

report: venv
	$(SNAKEMAKE) --report results/report.html

# Refresh requirements.lock: the newest versions within pyproject.toml's ranges, resolved in a
# fresh environment of this Python (then run `make test` on every supported Python).
lock:
	rm -rf .lock-venv
	$(PYTHON) -m venv .lock-venv
	.lock-venv/bin/python -m pip install -q -e ".[test,docs]"
	.lock-venv/bin/python -m pip freeze --exclude-editable > requirements.lock
	rm -rf .lock-venv

clean:
	rm -rf results .snakemake report.html site
