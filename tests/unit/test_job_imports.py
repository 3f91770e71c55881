"""Every job imports only what it uses: a fresh process runs a script's imports and we look at sys.modules.

The libraries a job does not need cost it start-up time (casadi, OMPL, pandas, matplotlib each
0.1 to 0.8 s on this machine): a planning job loads no casadi, a tuning job no OMPL or casadi, a
planning or optimisation job no scipy, a segment job no pandas (nor, by its imports, yaml or difflib), a
report job no solver. The
Snakemake master, reading prepared stations from the cache, loads no robot library at all.
"""

from __future__ import annotations

import ast
import json
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
SCRIPTS = ROOT / "workflow" / "scripts"
SOLVERS = {"casadi", "ompl", "clarabel"}
# loaded where they are used, not by a segment job's imports: yaml (a built-in robot's motor data, read when its
# cell is built the first time, from the store after that), difflib (the hint of a bad name)
LAZY = {"yaml", "difflib"}
# rule -> libraries its job must not load
FORBIDDEN = {
    "prepare_station": SOLVERS | {"pandas", "matplotlib"},
    "plan_path": {"casadi", "clarabel", "pandas", "matplotlib", "jsonschema", "scipy"} | LAZY,
    "tune_velocity": {"casadi", "ompl", "pandas", "matplotlib", "jsonschema", "scipy"} | LAZY,
    "solve_ocp": {"ompl", "clarabel", "pandas", "matplotlib", "jsonschema", "scipy"} | LAZY,
    "solve_takt_point": {"ompl", "clarabel", "pandas", "matplotlib", "jsonschema", "scipy"} | LAZY,
    "collect_tables": SOLVERS | {"pandas", "pinocchio", "coal", "matplotlib"},
    "collect_takt_points": SOLVERS | {"pandas", "pinocchio", "coal", "matplotlib"},
    "report_station": SOLVERS | {"matplotlib", "coal"},
    "page_station": SOLVERS | {"matplotlib", "pinocchio", "coal"},
    "summarize_stations": SOLVERS | {"matplotlib", "pinocchio", "coal"},
    "report_line": SOLVERS,
    "report_takt": {"casadi", "ompl", "clarabel", "matplotlib", "pinocchio", "coal"},
    "takt_gaps": {"casadi", "ompl", "clarabel", "matplotlib", "pinocchio", "coal"},
    "plot_pareto": SOLVERS,
    "plot_segments": SOLVERS,
    "plot_tcp": SOLVERS,
    "plot_cspace": SOLVERS,
    "plot_rate_limit": SOLVERS,
    "export_trajectory": SOLVERS | {"matplotlib"},
    "export_program": SOLVERS | {"matplotlib", "jsonschema"},
    "export_takt": SOLVERS | {"matplotlib"},
    "program_takt": SOLVERS | {"matplotlib", "jsonschema"},
    "playback_takt": SOLVERS | {"matplotlib", "jsonschema"},
    "approach_moves": {"casadi", "ompl", "matplotlib", "jsonschema"},
    "sweep_pair": {"casadi", "pandas", "matplotlib", "jsonschema"},
    "order_welds": SOLVERS | {"matplotlib", "pinocchio", "coal"},
    "order_path": SOLVERS | {"matplotlib", "pinocchio", "coal"},
    "coordinate_cell": SOLVERS | {"jsonschema", "scipy"},
    "coordinate_takt": SOLVERS | {"jsonschema", "scipy"},
    "report_cell": SOLVERS | {"matplotlib", "pinocchio", "coal"},
    "review_run": SOLVERS | {"matplotlib", "pinocchio", "coal"},
    "compare_scenarios": SOLVERS | {"matplotlib", "pinocchio", "coal"},
    "track_trajectory": SOLVERS | {"pandas", "matplotlib", "jsonschema"},
    "report_tracking": SOLVERS,
    "playback_station": SOLVERS | {"matplotlib", "jsonschema"},
    "playback_cell": SOLVERS | {"matplotlib", "jsonschema"},
}


def loaded_by(code: str) -> set[str]:
    probe = code + "\nimport sys, json\nprint(json.dumps(sorted({m.split('.')[0] for m in sys.modules})))"
    r = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, cwd=ROOT)
    assert r.returncode == 0, r.stderr[-2000:]
    return set(json.loads(r.stdout.splitlines()[-1]))


def script_imports(rule: str) -> str:
    tree = ast.parse((SCRIPTS / f"{rule}.py").read_text())
    return "\n".join(ast.unparse(n) for n in tree.body if isinstance(n, (ast.Import, ast.ImportFrom)))


def test_every_script_is_covered():
    assert {p.stem for p in SCRIPTS.glob("*.py")} == set(FORBIDDEN)


@pytest.mark.parametrize("rule", sorted(FORBIDDEN))
def test_a_job_loads_only_what_it_uses(rule):
    assert not loaded_by(script_imports(rule)) & FORBIDDEN[rule]


def test_loading_a_prepared_station_solves_nothing_and_needs_no_schema(tmp_path):
    """load_prepared builds the robot and the cell: pinocchio and coal, but not the station checker's
    schema validation (jsonschema) nor any solver."""
    from ecomotion.station.prepared import prepare, write_prepared

    f = tmp_path / "station.json"
    write_prepared(prepare(ROOT / "stations" / "tiny"), f)
    mods = loaded_by(f"from ecomotion.station.build import load_prepared\nload_prepared({str(f)!r})")
    assert {"pinocchio", "coal"} <= mods and not mods & (SOLVERS | {"jsonschema", "pandas"})


def test_loading_a_cell_record_solves_nothing(tmp_path):
    from ecomotion.station.prepared import prepared_station

    p = prepared_station(ROOT / "stations" / "tiny", {}, tmp_path)
    mods = loaded_by(f"from ecomotion.station.build import load_cell\nload_cell({p.geometry_digest!r}, 0.01, {str(tmp_path)!r})")
    assert {"pinocchio", "coal"} <= mods and not mods & (SOLVERS | {"jsonschema", "pandas"})


def test_reading_a_segment_jobs_inputs_loads_no_pandas(tmp_path):
    """Reading a trajectory and a table at run time, not only importing io, leaves pandas unloaded."""
    import numpy as np

    from ecomotion.dynamics.trajectory import MidpointTrajectory
    from ecomotion.results import columns
    from ecomotion.results.io import write_rows, write_trajectory

    z = np.zeros((4, 2))
    write_trajectory(MidpointTrajectory(np.array([0.1]), 3, z, z, z[:3], z[:3]), tmp_path / "t.parquet", "ok", 3)
    write_rows(columns.PLAN_STATS, [columns.PLAN_STATS.row(segment=0, status="ok")], tmp_path / "s.parquet")
    mods = loaded_by(f"from ecomotion.results.io import read_columns, read_trajectory\n"
                     f"read_trajectory({str(tmp_path / 't.parquet')!r})\nread_columns({str(tmp_path / 's.parquet')!r})")
    assert "pandas" not in mods


def test_writing_a_segment_jobs_outputs_loads_no_pandas(tmp_path):
    """pa.array imports pandas (to ask whether its argument is a pandas object): the writers build their
    columns without it, for every output of a segment job (a path, a trajectory, rows, iteration records)."""
    mods = loaded_by(f"""import dataclasses
import numpy as np
from ecomotion.dynamics.trajectory import MidpointTrajectory
from ecomotion.ocp.trust_region import IterationLog
from ecomotion.results import columns
from ecomotion.results.io import path_columns, write_columns, write_records, write_rows, write_trajectory
d = {str(tmp_path)!r}
z = np.zeros((4, 2))
write_columns(path_columns(z, z[:, 0]), d + "/p.parquet", meta={{"status": "ok"}})
write_trajectory(MidpointTrajectory(np.array([0.1]), 3, z, z, z[:3], z[:3]), d + "/t.parquet", "ok", 3)
write_rows(columns.OCP_SUMMARY, [columns.OCP_SUMMARY.row(segment=0, status="ok")], d + "/s.parquet")
write_records([dataclasses.asdict(IterationLog(0, True, 1.0, 0.0, 0.0, 0.1, 0.1, 0, 0, 0.0, 0.1, True, "Solved", 3,
                                               0.1))], d + "/i.parquet")
""")
    assert "pandas" not in mods


def test_the_master_reads_cached_stations_without_robot_libraries(tmp_path):
    from ecomotion.station.prepared import prepared_station

    cache = tmp_path / "cache"
    prepared_station(ROOT / "stations" / "tiny", {}, cache)
    mods = loaded_by("from ecomotion.station.prepared import prepared_station\n"
                     f"p = prepared_station({str(ROOT / 'stations' / 'tiny')!r}, {{}}, {str(cache)!r})\n"
                     "from ecomotion.jobs.params import plan_params\nplan_params(p, p.segments()[0])")
    assert not mods & (SOLVERS | {"pinocchio", "coal", "jsonschema", "pandas", "matplotlib"})


def test_reading_the_workflow_imports_no_robot_library():
    """The package imports of the Snakefile and its rule files (every statement that imports from ecomotion at
    a line's start), as the Snakemake process runs them when it reads the workflow: neither pinocchio, coal nor
    pandas (the exports' sample and frame rates come from export/rates.py, the run's summary reads its tables
    at the end). Every Snakemake command reads the workflow, twice per SLURM job."""
    import re

    files = [ROOT / "Snakefile", *sorted((ROOT / "workflow" / "rules").glob("*.smk"))]
    lines = sorted({m for f in files for m in re.findall(r"^(?:from|import) ecomotion\b.*$", f.read_text(), re.M)})
    assert len(lines) >= 10, lines
    mods = loaded_by("\n".join(lines))
    assert not mods & (SOLVERS | {"pinocchio", "coal", "pandas", "matplotlib", "scipy", "trimesh"})


def test_planning_and_tuning_at_run_time_load_neither_scipy_nor_pandas(tmp_path):
    """Not only the imports: a segment of the tiny station planned and tuned (the default dynamics, with
    friction: its time scale is a bounded Brent minimum, once scipy's) and their outputs written, as the
    jobs do it, in one process; scipy and pandas stay unloaded, casadi too."""
    from ecomotion.jobs.params import plan_params, timing_params
    from ecomotion.station.prepared import prepared_station

    p = prepared_station(ROOT / "stations" / "tiny", {}, tmp_path)
    sg = p.segments()[0]
    assert timing_params(p, sg, 1e-8)["drives"]["friction"]
    mods = loaded_by(f"""import json
from ecomotion.results.io import write_trajectory
from ecomotion.station.build import load_cell
from ecomotion.steps.plan import plan_step
from ecomotion.steps.tune import tune_step
pp, tp = json.loads({json.dumps(plan_params(p, sg))!r}), json.loads({json.dumps(timing_params(p, sg, 1e-8))!r})
cell = load_cell(pp["planning"], pp["clearance_m"], {str(tmp_path)!r})
path, row = plan_step(cell, pp["index"], pp["q_start"], pp["q_end"], pp["planner"])
assert row["status"] == "ok", row
cell = load_cell(tp["geometry"], tp["clearance_m"], {str(tmp_path)!r}, tp["drives"], tp["objective"], tp["torque_rate"])
trajectory, row = tune_step(cell, tp["segment"], path.vertices, tp["c_e"], tp["N"])
assert row["status"] == "ok", row
write_trajectory(trajectory, {str(tmp_path / "t.parquet")!r}, "ok", tp["N"])
""")
    assert {"ompl", "clarabel"} <= mods and not mods & {"scipy", "pandas", "casadi"}


def test_a_urdf_robots_segment_job_loads_no_yaml_at_run_time(tmp_path):
    """A robot from a URDF of the station's own (tiny_edit) has no built-in motor data file to read: building
    its cell and planning a segment, as the job does, leaves yaml unloaded (a built-in robot's job reads its
    motor data with it); its mesh comes from the store, without trimesh and SciPy (0.5 s to import)."""
    from ecomotion.jobs.params import plan_params
    from ecomotion.station.prepared import prepared_station

    p = prepared_station(ROOT / "stations" / "tiny_edit", {}, tmp_path)
    pp = plan_params(p, p.segments()[0])
    mods = loaded_by(f"""import json
from ecomotion.station.build import load_cell
from ecomotion.steps.plan import plan_step
pp = json.loads({json.dumps(pp)!r})
cell = load_cell(pp["planning"], pp["clearance_m"], {str(tmp_path)!r})
path, row = plan_step(cell, pp["index"], pp["q_start"], pp["q_end"], pp["planner"])
assert row["status"] == "ok", row
""")
    # its post is an STL mesh, read by trimesh once (when the station was prepared) and by the job from the store
    assert "ompl" in mods and not mods & {"yaml", "pandas", "casadi", "trimesh", "scipy"}
