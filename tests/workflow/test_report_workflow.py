"""The station reports end to end on the tiny station, in a temporary copy of the project:
tables against the trajectories, figures, the MCAP export against its Parquet twin, `--report`."""

import json
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

ROOT = Path(__file__).resolve().parents[2]
SNAKEMAKE = [sys.executable, "-m", "snakemake"]
pytestmark = pytest.mark.slow
sys.path.insert(0, str(ROOT / "tests" / "unit"))


def smk(cwd, *args):
    r = subprocess.run(SNAKEMAKE + ["--configfile", "config/test/config.yaml", *args], cwd=cwd,
                       capture_output=True, text=True)
    if r.returncode != 0:
        raise AssertionError(r.stdout[-3000:] + r.stderr[-3000:])
    return r


@pytest.fixture(scope="module")
def project(tiny_copy):
    return tiny_copy  # the session's run of the tiny station (conftest.py), this module's copy


def test_tables_agree_with_the_trajectories(project):
    from ecomotion.dynamics.energy import electrical_energy
    from ecomotion.results.columns import PARETO, SEGMENTS, STATION, SUMMARY
    from ecomotion.results.io import read_trajectory
    from ecomotion.station.check import load_station

    res = project / "results" / "tiny" / "base"
    st = load_station(project / "stations" / "tiny")
    seg = pd.read_parquet(res / "report" / "segments.parquet")
    assert list(seg.columns) == SEGMENTS.names
    assert len(seg) == 3 * 2 * 2  # segments x weights x methods
    folder = {"velocity_tuned": "tune_velocity", "optimized": "solve_ocp"}
    for _, r in seg.iterrows():
        traj, meta = read_trajectory(res / folder[r["method"]] / f"seg{r['segment']:02d}" / f"ce{r['c_e']:g}.parquet")
        assert meta["status"] == r["status"]
        if traj is None:
            assert not r["valid"] and np.isnan(r["electrical_energy_j"])
            continue
        assert r["travel_time_s"] == pytest.approx(traj.duration, rel=1e-12)
        assert r["energy_nm2s"] == pytest.approx(float(np.sum(traj.interval_h[:, None] * traj.u**2)), rel=1e-9)
        assert r["electrical_energy_j"] == pytest.approx(electrical_energy(st.robot.motors, traj).electrical_energy_j)
    station = pd.read_parquet(res / "report" / "station.parquet")
    assert list(station.columns) == STATION.names
    for _, r in station.iterrows():
        s = seg[(seg["c_e"] == r["c_e"]) & (seg["method"] == r["method"])]
        assert r["cycle_travel_time_s"] == pytest.approx(s["travel_time_s"].sum())
        assert r["electrical_energy_j"] == pytest.approx(s["electrical_energy_j"].sum())
        assert r["failed"] == (~s["valid"] & ~s["fallback"]).sum()
    pareto = pd.read_parquet(res / "report" / "pareto.parquet")
    assert list(pareto.columns) == PARETO.names and len(pareto) == 4
    summary = pd.read_parquet(project / "results" / "summary.parquet")
    assert list(summary.columns) == SUMMARY.names
    assert list(summary["station"]) == ["tiny", "tiny"]
    op = station[station["method"] == "optimized"].set_index("c_e")["cycle_travel_time_s"]
    assert np.allclose(summary.set_index("c_e")["optimized_cycle_travel_time_s"], op)
    html = (res / "report" / "station.html").read_text()
    assert "<table>" in html and "electrical_energy_j" in html
    assert "electrical" in (res / "report" / "comparison.txt").read_text()


def test_figures(project):
    fig = project / "results" / "tiny" / "base" / "report" / "figures"
    names = ["pareto"] + [f"ce{c}/tcp" for c in ("0", "1e-08")]
    names += [f"ce{c}/segments/seg{k:02d}" for c in ("0", "1e-08") for k in range(3)]
    for n in names:
        for ext in ("png", "svg"):
            assert (fig / f"{n}.{ext}").stat().st_size > 10_000, n
    assert not (fig / "cspace.png").exists()  # six joints: no configuration-space plot


def test_export_reads_back(project):
    from test_report import check_mcap_against_samples

    from ecomotion.results.io import read_meta, read_trajectory
    from ecomotion.station.check import load_station

    res = project / "results" / "tiny" / "base"
    st = load_station(project / "stations" / "tiny")
    for ce in ("0", "1e-08"):
        samples = pd.read_parquet(res / "export" / f"ce{ce}_samples.parquet")
        meta = read_meta(res / "export" / f"ce{ce}_samples.parquet")
        check_mcap_against_samples(res / "export" / f"ce{ce}.mcap", samples, st.robot.joint_names)
        trajs = [read_trajectory(res / "solve_ocp" / f"seg{k:02d}" / f"ce{ce}.parquet")[0] for k in range(3)]
        assert meta["duration_s"] == pytest.approx(sum(t.duration for t in trajs))
        for k, tr in enumerate(trajs):  # the samples are the optimised trajectories, back to back
            rows = samples[samples["segment"] == k]
            q, _, _ = tr.sample(rows["t_s"].to_numpy() - meta["segment_start_s"][str(k)])
            assert np.allclose(rows[[f"q{j + 1}_rad" for j in range(6)]].to_numpy(), q, atol=1e-12)


def test_report_html(project):
    smk(project, "--report", "report.html")
    html = (project / "report.html").read_text()
    assert len(html) > 500_000
    for name in ("pareto.png", "tcp.png", "seg00.png", "station.html", "summary.html"):
        assert name in html, name


def test_a_line_reuses_the_station_run_and_puts_it_against_the_takt(project):
    """A line of the tiny station: only the line's own job runs (the station's jobs are the cached ones of the
    station run), and line.parquet carries the station table's cycle times against the line's takt."""
    from ecomotion.results.columns import LINE

    (project / "lines").mkdir(exist_ok=True)
    (project / "lines" / "tiny_line.yaml").write_text("takt_s: 1.0\nstations:\n  - station: tiny\n")
    r = smk(project, "--cores", "2", "--config", "lines=[tiny_line]", "--", "results/lines/tiny_line/line.parquet")
    stats = r.stdout + r.stderr
    ran = dict(re.findall(r"^(\w+)\s+(\d+)$", stats.split("Job stats:")[1].split("\n\n")[0], re.M))
    assert set(ran) == {"report_line", "total"}, stats[-2000:]
    line = pd.read_parquet(project / "results" / "lines" / "tiny_line" / "line.parquet")
    station = pd.read_parquet(project / "results" / "tiny" / "base" / "report" / "station.parquet")
    assert list(line.columns) == LINE.names and len(line) == len(station) + 1
    at = line[line["method"] == "at_takt"].iloc[0]  # issue 30: 1 s cannot be met, the row says so
    assert not at["meets_takt"] and at["slack_s"] < 0 and at["bottleneck"] and np.isnan(at["electrical_energy_kj"])
    assert (project / "results" / "lines" / "tiny_line" / "energy_at_takt.png").stat().st_size > 10_000
    for _, a in line[line["method"] != "at_takt"].iterrows():
        b = station[(station["c_e"] == a["c_e"]) & (station["method"] == a["method"])].iloc[0]
        assert a["cycle_time_s"] == pytest.approx(b["cycle_time_s"])
        assert a["takt_margin_s"] == pytest.approx(1.0 - b["cycle_time_s"]) and a["bottleneck"]
    assert (project / "results" / "lines" / "tiny_line" / "takt.png").stat().st_size > 10_000
    assert "line tiny_line: takt 1.00 s" in (project / "results" / "lines" / "tiny_line" / "line.txt").read_text()
    # a bad line file: one line naming the file and the field, no job
    (project / "lines" / "bad.yaml").write_text("takt_s: 1.0\nstations:\n  - station: tiny\n  - station: tiny\n")
    bad = subprocess.run(SNAKEMAKE + ["--configfile", "config/test/config.yaml", "--cores", "2", "--config",
                                      "lines=[bad]"], cwd=project, capture_output=True, text=True)
    out = bad.stdout + bad.stderr
    assert bad.returncode != 0
    assert [x for x in out.splitlines() if "ecomotion" in x] == [
        "ecomotion: bad line: lines/bad.yaml: stations[1].station: station 'tiny' is listed twice (also stations[0]) "
        "(a station is one place in the flow; give the second one its own station file)"], out[-2000:]
    assert "Job stats" not in out


def test_energy_at_takt_chooses_verified_motions_of_the_run(project):
    """Issue 30 on the tiny station: without a takt its fronts and no allocation; with a config takt target
    between its fastest and slowest cycle only report_takt reruns, the allocation meets the takt with no
    more energy than the best single weight, and every chosen motion is a trajectory of the run that passes
    the verdict and the independent dense clearance check again."""
    from dense_clearance import dense_trajectory_clearance

    from ecomotion.acceptance.verdict import judge
    from ecomotion.results.columns import TAKT, TAKT_FRONTS
    from ecomotion.results.io import read_meta, read_trajectory
    from ecomotion.station.check import load_station

    res = project / "results" / "tiny" / "base"
    tab = pd.read_parquet(res / "report" / "takt.parquet")
    assert list(tab.columns) == TAKT.names and set(tab["status"]) == {"no_takt"}
    station = pd.read_parquet(res / "report" / "station.parquet")
    takt = float(station["cycle_time_s"].min() + station["cycle_time_s"].max()) / 2
    (project / "config" / "takt.yaml").write_text(f"takt_targets:\n  tiny: {takt!r}\n")
    rel = res.relative_to(project)
    r = subprocess.run(SNAKEMAKE + ["--configfile", "config/test/config.yaml", "config/takt.yaml", "--cores", "1",
                                    "--", str(rel / "report" / "takt.parquet"), str(rel / "export" / "takt.mcap"),
                                    str(rel / "program" / "takt" / "replay.parquet"), str(rel / "playback" / "takt.html")],
                       cwd=project, capture_output=True, text=True)
    stats = r.stdout + r.stderr
    assert r.returncode == 0, stats[-3000:]
    ran = dict(re.findall(r"^(\w+)\s+(\d+)$", stats.split("Job stats:")[1].split("\n\n")[0], re.M))
    assert set(ran) == {"report_takt", "export_takt", "program_takt", "playback_takt", "total"}, stats[-2000:]
    tab = pd.read_parquet(res / "report" / "takt.parquet")
    fronts = pd.read_parquet(res / "report" / "takt_fronts.parquet")
    assert list(fronts.columns) == TAKT_FRONTS.names
    cyc = tab[tab["segment"] == -1].set_index("plan")
    assert cyc.loc["allocation", "status"] == "optimal" and cyc.loc["allocation", "cycle_time_s"] <= takt
    assert cyc.loc["allocation", "takt_source"] == "config takt_targets"
    if cyc.loc["single_weight", "meets_takt"]:
        assert cyc.loc["allocation", "electrical_energy_j"] <= cyc.loc["single_weight", "electrical_energy_j"] + 1e-5
    chosen = fronts[fronts["chosen"]]
    assert len(chosen) == 3 and chosen["on_front"].all() and chosen["valid"].all()
    st = load_station(project / "stations" / "tiny")
    cm = st.collision_model()
    folder = {"velocity_tuned": "tune_velocity", "optimized": "solve_ocp"}
    samples, meta = pd.read_parquet(res / "export" / "takt_samples.parquet"), read_meta(res / "export" / "takt_samples.parquet")
    assert meta["allocation_status"] == "optimal" and meta["duration_s"] == pytest.approx(chosen["travel_time_s"].sum())
    for _, c in chosen.iterrows():
        traj, _ = read_trajectory(res / folder[c["method"]] / f"seg{c['segment']:02d}" / f"ce{c['c_e']:g}.parquet")
        assert traj.duration == pytest.approx(c["travel_time_s"], rel=1e-12)
        rows = samples[samples["segment"] == c["segment"]]  # the export plays the chosen motion
        assert set(rows["method"]) == {c["method"]} and meta["c_e"][str(c["segment"])] == c["c_e"]
        q, _, _ = traj.sample(rows["t_s"].to_numpy() - meta["segment_start_s"][str(c["segment"])])
        assert np.allclose(rows[[f"q{j + 1}_rad" for j in range(6)]].to_numpy(), q, atol=1e-12)
        v = judge(st.robot, traj, cm)
        assert v.ok, v.reason
        assert dense_trajectory_clearance(cm, traj, step_m=2e-3).min_clearance_m >= cm.d_c
    assert "least electrical energy at the takt" in (res / "report" / "takt.txt").read_text()
    # the robot programs and the playback follow the allocation: its motions, each format replayed and checked
    replay, rmeta = pd.read_parquet(res / "program" / "takt" / "replay.parquet"), read_meta(res / "program" / "takt" / "replay.parquet")
    assert rmeta["allocation_status"] == "optimal" and rmeta["c_e"] == meta["c_e"]
    assert (replay["status"] == "ok").all() and replay["c_e"].isna().all(), replay[["format", "piece", "reason"]]
    for fmt, g in replay.groupby("format"):
        moves = g[g["kind"] == "move"].sort_values("piece")
        assert list(moves["method"]) == list(chosen.sort_values("segment")["method"]), fmt
        assert moves["planned_s"].to_numpy() == pytest.approx(chosen.sort_values("segment")["travel_time_s"].to_numpy())
    assert "allocation at takt" in (res / "program" / "takt" / "replay.txt").read_text()
    page = (res / "playback" / "takt.html").read_text()
    assert "allocation at takt" in page
    from mcap.reader import make_reader

    with open(res / "playback" / "takt.mcap", "rb") as f:
        scene = {m.name: m.metadata for m in make_reader(f).iter_metadata()}
    assert scene["ecomotion"]["allocation_status"] == "optimal"
    assert json.loads(scene["ecomotion"]["c_e"]) == meta["c_e"]


def test_a_time_constrained_solve_fills_a_gap_of_the_fronts(project):
    """Issue 30 with config takt_refine on the tiny station: one gap of its fronts is solved once more within
    its midpoint (the checkpoint takt_gaps, a solve_takt_point job), no sweep job runs again, and the point
    meets its bound, passes the verdict and the dense clearance check again, lies at or below the line between
    its neighbours and is in the fronts table; off again, the fronts are the sweep's."""
    from dense_clearance import dense_trajectory_clearance

    from ecomotion.acceptance import OPTIMIZED_LIMIT_TOL, judge
    from ecomotion.results.columns import TAKT_FRONTS, TAKT_POINT
    from ecomotion.results.io import read_trajectory
    from ecomotion.station.check import load_station

    res = project / "results" / "tiny" / "base"
    station = pd.read_parquet(res / "report" / "station.parquet")
    takt = float(station["cycle_time_s"].min() + station["cycle_time_s"].max()) / 2
    (project / "config" / "refine.yaml").write_text(f"takt_targets:\n  tiny: {takt!r}\n"
                                                    "takt_refine: {max_points: 1, gap_s: 0.02}\n")
    targets = [str(res.relative_to(project) / "report" / "takt.parquet"),
               str(res.relative_to(project) / "export" / "takt.mcap")]
    r = smk(project, "config/refine.yaml", "--cores", "1", "--", *targets)
    out = r.stdout + r.stderr
    rules = set(re.findall(r"\(Rule: (\w+)\)", out))
    assert {"takt_gaps", "solve_takt_point", "collect_takt_points", "report_takt", "export_takt"} <= rules, out[-3000:]
    assert not rules & {"plan_path", "tune_velocity", "solve_ocp", "report_station"}, out[-3000:]
    points = pd.read_parquet(res / "report" / "takt_points.parquet")
    assert list(points.columns) == TAKT_POINT.names and len(points) == 1
    p = points.iloc[0]
    assert p["valid"] and p["within_bound"] and p["travel_time_s"] <= p["time_bound_s"], p["reason"]
    assert p["electrical_energy_j"] <= p["interpolated_energy_j"] + 1e-9 * p["electrical_energy_j"]
    fronts = pd.read_parquet(res / "report" / "takt_fronts.parquet")
    assert list(fronts.columns) == TAKT_FRONTS.names
    tb = fronts[fronts["method"] == "time_bounded"]
    assert len(tb) == 1 and tb["on_front"].all() and tb["time_bound_s"].iloc[0] == p["time_bound_s"]
    seg = f"seg{int(p['segment']):02d}"
    traj, meta = read_trajectory(res / "solve_takt" / seg / f"t{p['time_bound_s']:.3f}.parquet")
    assert meta["status"] == p["status"] and traj.duration == pytest.approx(p["travel_time_s"], rel=1e-12)
    st = load_station(project / "stations" / "tiny")
    cm = st.collision_model()
    v = judge(st.robot, traj, cm, OPTIMIZED_LIMIT_TOL)
    assert v.ok, v.reason
    assert dense_trajectory_clearance(cm, traj, step_m=2e-3).min_clearance_m >= cm.d_c
    smk(project, "--cores", "1", "--", targets[0])  # takt_refine off: the sweep's fronts again
    assert not (pd.read_parquet(res / "report" / "takt_fronts.parquet")["method"] == "time_bounded").any()
