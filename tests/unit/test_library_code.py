"""The package code a job runs is tracked (issue 25): every rule with a script has the digest of the modules
its script imports, transitively, and an edit reruns exactly the jobs whose scripts reach the module; a rule
that runs its script by ecomotion.jobs.run has the script's own code in it too."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from ecomotion.jobs import code, run

ROOT = Path(__file__).resolve().parents[2]
SCRIPTS = ROOT / "workflow" / "scripts"
SEGMENT_RULES = ("plan_path", "tune_velocity", "solve_ocp", "sweep_pair", "order_path", "solve_takt_point")


def test_the_closure_follows_the_imports_and_leaves_out_the_standalone_branch():
    ocp = code.closure(SCRIPTS / "solve_ocp.py")
    assert {"ecomotion.ocp.trust_region", "ecomotion.dynamics.wrist", "ecomotion.geometry.certificate"} <= set(ocp)
    plan = code.closure(SCRIPTS / "plan_path.py")
    assert "ecomotion.planning" in plan and not any(m.startswith(("ecomotion.ocp", "ecomotion.timing")) for m in plan)
    report = code.closure(SCRIPTS / "report_station.py")
    assert not any(m.startswith(("ecomotion.geometry", "ecomotion.ocp", "ecomotion.planning")) for m in report)
    # jobs/standalone.py (the scripts' by-hand branch) brings in the params of every step: not the job's code
    assert "ecomotion.jobs.standalone" not in plan


@pytest.fixture
def package(tmp_path):
    """A copy of the package and two scripts: one reaching ocp/trust_region.py, one not."""
    pkg = tmp_path / "ecomotion"
    shutil.copytree(code.PACKAGE, pkg, ignore=shutil.ignore_patterns("__pycache__"))
    (tmp_path / "ocp_job.py").write_text("from ecomotion.steps.optimize import ocp_step\n")
    (tmp_path / "plan_job.py").write_text(
        'if "snakemake" in globals():\n    from ecomotion.steps.plan import plan_step\n'
        "else:\n    from ecomotion.jobs.standalone import standalone\n")
    return tmp_path, pkg


def digests(tmp, pkg):
    code._parsed.cache_clear()
    return code.library_digest(tmp / "ocp_job.py", pkg), code.library_digest(tmp / "plan_job.py", pkg)


def test_an_edit_changes_the_digest_of_the_jobs_that_run_it_and_no_other(package):
    tmp, pkg = package
    before = digests(tmp, pkg)
    f = pkg / "ocp" / "trust_region.py"
    src = f.read_text()
    f.write_text(src.replace("_RUN_SLACK = 0.04", "_RUN_SLACK = 0.05"))
    after = digests(tmp, pkg)
    assert after[0] != before[0] and after[1] == before[1]
    # a comment or a docstring changes no code
    f.write_text(src.replace('"""Step (iii)\'s iteration', '"""Step (iii)\'s own iteration', 1) + "\n# a comment\n")
    assert digests(tmp, pkg) == before
    # a module both reach: both
    g = pkg / "station" / "cycle.py"
    g.write_text(g.read_text() + "\nEXTRA = 1\n")
    again = digests(tmp, pkg)
    assert again[0] != before[0] and again[1] != before[1]


def test_every_rule_with_a_script_has_the_library_param():
    """Parsed by Snakemake: each rule that runs a script carries the digest of its script's code."""
    from snakemake.api import SnakemakeApi
    from snakemake.settings.enums import Quietness
    from snakemake.settings.types import (ConfigSettings, DAGSettings, OutputSettings, ResourceSettings,
                                          StorageSettings, WorkflowSettings)

    with SnakemakeApi(OutputSettings(quiet={Quietness.ALL})) as api:
        wf = api.workflow(resource_settings=ResourceSettings(cores=1),
                          config_settings=ConfigSettings(configfiles=[ROOT / "config/test/config.yaml"]),
                          storage_settings=StorageSettings(), workflow_settings=WorkflowSettings(),
                          snakefile=ROOT / "Snakefile", workdir=ROOT)
        wf.dag(DAGSettings())
        rules = [r for r in wf._workflow.rules if r.script]
        assert len(rules) >= 20
        for r in rules:
            script = Path(r.basedir.join(r.script).get_path_or_uri(secret_free=True))
            assert r.params.library == code.library_digest(script), r.name
        # the segment jobs run their scripts by ecomotion.jobs.run (a shell rule): the digest covers the script too
        runs = {r.name: r for r in wf._workflow.rules if run.script_of(r.shellcmd)}
        assert set(SEGMENT_RULES) <= set(runs)
        for name, r in runs.items():
            assert r.shellcmd == run.command(name), name
            assert r.params.library == code.library_digest(SCRIPTS / f"{name}.py", run=True), name


def test_a_run_rules_digest_covers_its_script_and_the_runner(package):
    """A shell rule is rerun by Snakemake when its command changes, not its script: the script's code and the
    runner's modules are in its digest (a comment or a docstring is not)."""
    tmp, pkg = package
    script = tmp / "plan_job.py"

    def digest():
        code._parsed.cache_clear()
        return code.library_digest(script, pkg, run=True)

    before = digest()
    assert before != code.library_digest(script, pkg)  # not the digest of a script: rule
    src = script.read_text()
    script.write_text(src + "X = 1\n")
    assert digest() != before
    script.write_text(src + "# a comment\n")
    assert digest() == before
    f = pkg / "jobs" / "run.py"
    f.write_text(f.read_text().replace("_MAX_TEXT = 100_000", "_MAX_TEXT = 90_000"))
    assert digest() != before
