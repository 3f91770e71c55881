"""The review page and the comparison of two results, on made-up tables whose numbers are known."""

from __future__ import annotations

import re

import numpy as np
import pandas as pd
import pytest

from ecomotion.report import compare, review, review_lines, tables
from ecomotion.report.html import cycle_bar, relative
from ecomotion.results import columns

PLANT = {"cycles_per_year": 100000, "price_per_kwh": 0.2, "currency": "SEK", "co2_kg_per_kwh": 0.5}
PROCESS = {"weld_times_s": [0.5, 0.5], "fixed_time_s": 2.0, "takt_s": 5.0}
NAMES = [("home", "w1"), ("w1", "w2"), ("w2", "home")]


def segments(times: dict, clear_mm: float = 12.0, failed: tuple = ()) -> pd.DataFrame:
    """Segment rows: times[(method, c_e)] = travel time of each segment; energy = 10 x time, electrical = 100 x."""
    rows = []
    for (method, ce), ts in times.items():
        for k, t in enumerate(ts):
            bad = (method, ce, k) in failed
            rows.append(columns.SEGMENTS.row(
                segment=k, start=NAMES[k][0], end=NAMES[k][1], c_e=ce, method=method,
                status="failed" if bad else ("ok" if method == "velocity_tuned" else "converged"), valid=not bad,
                fallback=False, travel_time_s=np.nan if bad else t, energy_nm2s=np.nan if bad else 10 * t,
                electrical_energy_j=np.nan if bad else 100 * t, min_clearance_m=(clear_mm + k) / 1e3,
                peak_torque_ratio=0.9, peak_torque_rate_ratio=0.5, dynamics="rigid"))
    return pd.DataFrame(rows)


def moves() -> pd.DataFrame:
    return pd.DataFrame([columns.MOVES.row(weld=w, move=m, status="ok", travel_time_s=0.25, min_clearance_m=0.02,
                                           distance_m=0.05, line_rotation_rad=0.0, solver_status="optimal")
                         for w in ("w1", "w2") for m in ("approach", "depart")])


TIMES = {("velocity_tuned", 0.0): [1.0, 2.0, 1.5], ("optimized", 0.0): [0.8, 1.9, 1.0],
         ("velocity_tuned", 1e-8): [1.2, 2.2, 1.6], ("optimized", 1e-8): [1.1, 2.0, 1.7]}


@pytest.fixture
def station():
    seg = segments(TIMES)
    totals = tables.station_table(seg, PLANT, "paper", moves(), PROCESS, "rigid")
    return review.StationReview(
        "st", "base", totals, seg, moves(), tables.pareto_table(totals), None, "a made-up station", "rigid",
        0.01, "paper", {"station_html": "results/st/base/report/station.html"},
        [{"c_e": c, "segments": f"results/st/base/report/figures/ce{c:g}/segments",
          "playback": f"results/st/base/playback/ce{c:g}.html"} for c in (0.0, 1e-8)])


def test_the_overview_gives_the_cycle_against_the_takt_and_the_savings(station):
    rows = review.overview_rows(station)
    assert [r["c_e"] for r in rows] == [0.0, 1e-8]
    r = rows[0]
    # cycle = travel + 4 moves of 0.25 s + 2 welds of 0.5 s + 2 s fixed
    assert r["cycle_vt"] == pytest.approx(4.5 + 1 + 1 + 2) and r["cycle"] == pytest.approx(3.7 + 4)
    assert r["margin"] == pytest.approx(5.0 - 7.7) and r["saving_s"] == pytest.approx(0.8)
    # electrical 100 J per s of travel: (450 - 370) J a cycle, 1e5 cycles a year
    kwh = 80 / 3.6e6 * 1e5
    assert r["saving_kwh"] == pytest.approx(kwh)
    assert r["saving_cost"] == f"{kwh * 0.2:.0f} SEK" and r["saving_co2"] == pytest.approx(kwh * 0.5 / 1e3)
    assert r["split"] == "3.70 / 1.00 / 1.00 / 2.00"
    assert rows[1]["saving_s"] == pytest.approx(0.2) and rows[1]["saving_kwh"] == pytest.approx(20 / 3.6e6 * 1e5)


def test_the_bar_draws_the_four_parts_to_scale_and_the_takt():
    svg = cycle_bar([("x", {"travel": 2.0, "approach_depart": 1.0, "process": 0.0, "fixed": 1.0})], 5.0, 10.0, 102)
    widths = [float(w) for w in re.findall(r'<rect [^>]*width="([\d.]+)"', svg)]
    assert widths == pytest.approx([20.0, 10.0, 10.0])  # 100 px for 10 s, the empty process part left out
    assert re.search(r'<line x1="51.0"', svg)  # the takt at 5 s


def test_segments_are_ranked_by_travel_time_with_clearance_beside_d_c(station):
    rows = review.segment_rows(station, 0.0, "results/review.html")
    assert [r["segment"] for r in rows] == ["seg01", "seg02", "seg00"]  # 1.9, 1.0, 0.8 s
    assert [r["rank"] for r in rows] == [1, 2, 3]
    assert rows[0]["time_vt"] == 2.0 and rows[0]["change"] == pytest.approx(-5.0)
    assert rows[0]["clearance"] == pytest.approx(0.013) and rows[0]["d_c"] == 0.01
    assert 'href="st/base/report/figures/ce0/segments/seg01.png"' in rows[0]["figure"]
    assert 'href="st/base/playback/ce0.html"' in rows[0]["playback"]


def test_a_failed_optimisation_ranks_by_its_velocity_tuned_motion_and_is_flagged():
    seg = segments(TIMES, failed=(("optimized", 0.0, 0),))
    totals = tables.station_table(seg, PLANT, "paper", moves(), PROCESS)
    st = review.StationReview("st", "base", totals, seg, moves(), tables.pareto_table(totals))
    rows = {r["segment"]: r for r in review.segment_rows(st, 0.0, "results/review.html")}
    assert rows["seg00"]["time"] == 1.0 and rows["seg00"]["status"] == "failed" and not rows["seg00"]["valid"]


def test_the_page_is_self_contained_and_opens_on_the_station_table(station):
    html = review.review_page([station], page_path="results/review.html", report="results/report.html",
                              summary="results/summary.html")
    assert html.index('id="stations"') < html.index('id="st-st-base"')  # the overview comes first
    for header in ("Cycle time optimised [s]", "Cycle time velocity tuned [s]", "Travel time optimised [s]", "Takt [s]",
                   "Energy saving [kWh/year]", "CO2 saving [t/year]", "Smallest clearance [mm]", "d_c [mm]", "Peak torque / limit", "Solver status", "3D playback"):
        assert f">{header}</th>" in html, header
    assert "Dynamics: rigid" in html and 'href="report.html"' in html
    # nothing to load: no remote address, every src an embedded image
    assert not re.search(r'(src|href)="(https?:)?//', html)
    assert all(s.startswith("data:") for s in re.findall(r'src="([^"]*)"', html))
    assert "_" not in "".join(re.findall(r"<th[^>]*>([^<]*)</th>", html)).replace("d_c", "").replace("c_e", "")


def test_the_playback_column_only_where_a_playback_exists(station):
    assert ">3D playback</th>" in review.station_section(station, "results/review.html", "")
    station.weights = [{k: v for k, v in w.items() if k != "playback"} for w in station.weights]
    html = review.station_section(station, "results/review.html", "")
    assert ">3D playback</th>" not in html and "playback" not in html and ">Joint plot</th>" in html


def test_relative_links():
    assert relative("results/a/b.png", "results/review.html") == "a/b.png"
    assert relative("results/a/b.png", "review.html") == "results/a/b.png"


# -- comparison ------------------------------------------------------------------------------------------
def test_the_comparison_pairs_segments_by_their_ends_and_sums_the_cycle():
    a = segments(TIMES)
    times_b = {k: [1.1 * t for t in v] for k, v in TIMES.items() if k[1] == 0.0}  # B: 10 % slower, one weight
    b = segments(times_b, clear_mm=20.0)
    b = b[~((b["method"] == "optimized") & (b["segment"] == 2))]  # B lacks one segment
    sa = tables.station_table(a, PLANT, "paper", moves(), PROCESS)
    sb = tables.station_table(b, PLANT, "paper", moves(), PROCESS)
    cmp = compare.comparison_table(a, b, sa, sb)
    assert list(cmp.columns) == columns.COMPARISON.names
    seg = cmp[(cmp["c_e"] == 0.0) & (cmp["segment"] >= 0)].set_index(["method", "segment"])
    assert seg.loc[("velocity_tuned", 1), "travel_time_change_pct"] == pytest.approx(10.0)
    assert seg.loc[("velocity_tuned", 1), "b_min_clearance_m"] == pytest.approx(0.021)
    missing = seg.loc[("optimized", 2)]
    assert missing["b_status"] == "missing" and missing["b_segment"] == -2 and missing["status_changed"]
    cyc = cmp[cmp["segment"] == -1].set_index(["c_e", "method"])
    assert cyc.loc[(0.0, "velocity_tuned"), "a_travel_time_s"] == pytest.approx(4.5)
    assert cyc.loc[(0.0, "velocity_tuned"), "b_travel_time_s"] == pytest.approx(4.95)
    assert cyc.loc[(0.0, "velocity_tuned"), "cycle_time_change_pct"] == pytest.approx(100 * (4.95 + 4) / 8.5 - 100)
    assert cyc.loc[(0.0, "velocity_tuned"), "b_min_clearance_m"] == pytest.approx(0.020)
    assert cyc.loc[(1e-8, "optimized"), "b_status"] == "missing"  # B did not sweep 1e-8
    text = compare.format_totals("st", ("A", "B"), cmp, compare.input_changes({}, {})).splitlines()
    assert text[0] == "st (A = A, B = B): 0 inputs differ" and len(text) == 5
    assert text[1] == ("  c_e 0        velocity_tuned  cycle 8.50 -> 8.95 s, travel +10.0%, energy +10.0%, "
                       "electrical +10.0%")
    only_a = cyc.loc[(1e-8, "optimized"), "a_cycle_time_s"]
    assert text[4] == f"  c_e 1e-08    optimized       only in A (cycle {only_a:.2f} s)"
    html = compare.comparison_html("st: A against B", "A", "B", cmp, compare.input_changes({}, {}))
    assert "None: the same station file" in html and "Smallest clearance B [mm]" in html
    assert "<td class=\"t bad\">converged / missing</td>" in html and "<td class=\"t\">ok</td>" in html


def test_the_inputs_that_changed_are_listed_and_nothing_else():
    rec = {"key": "k1", "overrides": {}, "definition": {"settings": {"drives": {"friction": "auto"}, "N": 20},
                                                         "welds": [{"name": "w1", "xyz": [0, 0, 1]}]},
           "digests": {"robot": "r1", "tool": "t1"}, "files": {"stations/x/a.stl": "f1"}, "motors": None,
           "settings": {"dynamics": "drive model"}, "home": [0.0]}
    other = {**rec, "key": "k2", "overrides": {"drives": {"friction": False}},
             "definition": {"settings": {"drives": {"friction": False}, "N": 20},
                            "welds": [{"name": "w1", "xyz": [0, 0, 1.1]}]},
             "digests": {"robot": "r1", "tool": "t2"}, "settings": {"dynamics": "rigid"}, "home": [1.0]}
    ch = compare.input_changes(rec, other)
    assert list(ch.columns) == columns.COMPARISON_INPUTS.names
    assert dict(zip(ch["item"], zip(ch["a"], ch["b"]))) == {
        "definition.settings.drives.friction": ('"auto"', "false"),
        "definition.welds[0].xyz": ("[0, 0, 1]", "[0, 0, 1.1]"),
        "digests.tool": ('"t1"', '"t2"'),
        "overrides.drives.friction": ("", "false"),
        "settings.dynamics": ('"drive model"', '"rigid"')}  # not the cache key, not the solved home
    assert compare.input_changes(rec, rec).empty


def test_lines_and_cells_on_the_first_screen(station):
    from ecomotion.report.line import line_table

    line = line_table({"name": "l1", "takt_s": 7.0, "cycles_per_year": 1e5},
                      [("st", "base", station.totals), ("st2", "base", station.totals.assign(fixed_time_s=3.0))])
    cell = pd.DataFrame([columns.CELL.row(c_e=0.0, robot="cell", status="ok", busy_s=3.0, wait_s=0.5, waits=1,
                                          finish_s=3.5, cycle_time_s=4.0, min_clearance_m=0.08)])
    html = review.review_page([station], [review.LineReview("l1", line)], [review.CellReview("c1", "base", cell)])
    assert html.index('id="stations"') < html.index('id="lines"') < html.index('id="cells"') < html.index('id="st-st-base"')
    rows = review_lines.line_rows(review_lines.LineReview("l1", line))
    assert all(r["method"] == "optimized" for r in rows) and len(rows) == 4  # two stations, two weights
    assert {r["pos"] for r in rows} == {1, 2}
    assert ">80.0<" in html  # the cell's closest robots in mm


def _replay(ce, fmt, piece, status="ok", stretch=1.0, planned=1.0, reason=""):
    return columns.REPLAY.row(c_e=ce, format=fmt, piece=piece, block=max(piece, -1),
                              segment="" if piece < 0 else f"seg{piece:02d}", kind="cycle" if piece < 0 else "move",
                              label="r" if piece < 0 else "a -> b", planned_s=planned, replayed_s=planned * stretch,
                              stretch=stretch, targets=10, move_s=0.03, deviation_rad=1e-3, tolerance_rad=2e-3,
                              deviation_joint="joint_4", tcp_deviation_m=1e-3, min_clearance_m=0.0115,
                              velocity_ratio=0.99, torque_ratio=1.0, torque_rate_ratio=0.9, status=status, reason=reason)


def test_the_robot_programs_section_has_each_cycle_and_every_refused_or_slowed_piece(station):
    station.programs = pd.DataFrame([
        _replay(0.0, "rapid", 0, stretch=1.02), _replay(0.0, "rapid", 1), _replay(0.0, "rapid", -1, stretch=1.02,
                                                                                  planned=2.0),
        _replay(0.0, "ros2", 0), _replay(0.0, "ros2", 1, "refused", reason="deviation 1e-3 rad > 1e-4 rad"),
        _replay(0.0, "ros2", -1, "refused", planned=2.0, reason="seg01 move a -> b: deviation"),
        _replay(1e-8, "rapid", 0), _replay(1e-8, "rapid", -1, planned=2.0)])
    rows = review.program_rows(station)
    assert [(r["c_e"], r["format"], r["piece"]) for r in rows] == [
        (0.0, "rapid", -1), (0.0, "rapid", 0), (0.0, "ros2", -1), (0.0, "ros2", 1), (1e-8, "rapid", -1)]
    html = review.station_section(station, "results/review.html", "")
    assert "Robot programs: 2 of 3 whole-cycle programs accepted" in html
    for header in ("Format", "Stretch", "Added [s]", "Deviation [rad]", "Tolerance [rad]", "Smallest clearance [mm]",
                   "Torque / limit", "Reason"):
        assert f">{header}</th>" in html, header
    assert "ABB RAPID" in html and "whole cycle" in html and "+0.040" in html  # 2 s slowed by 2 %
    assert len(re.findall(r'<tr class="bad">', html.split("Robot programs")[1])) == 2  # the refused rows
    station.programs = None
    assert "Robot programs" not in review.station_section(station, "results/review.html", "")
