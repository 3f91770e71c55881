"""Energy at takt (issue 30): the per-segment fronts, the allocation against brute force, the infeasible takt,
the plans against the best single weight, and the line's rows at its takt."""

from itertools import product

import numpy as np
import pandas as pd
import pytest

from ecomotion.report import takt
from ecomotion.report.line import line_table
from ecomotion.results import columns


def brute(points, budget_s):
    """Least energy over every choice whose rounded-up microsecond times fit the rounded-down budget."""
    best = None
    B = takt.budget_ticks(budget_s)
    for choice in product(*[range(len(p)) for p in points]):
        t = sum(takt.ticks_up(points[k][j][0]) for k, j in enumerate(choice))
        e = sum(points[k][j][1] for k, j in enumerate(choice))
        if t <= B and (best is None or e < best[0] - 1e-9):
            best = (e, choice)
    return best


def random_points(rng, n_seg, n_pts):
    return [[(float(rng.uniform(0.2, 2.0)), float(rng.uniform(10.0, 500.0))) for _ in range(n_pts)]
            for _ in range(n_seg)]


@pytest.mark.parametrize("seed", range(12))
def test_allocation_equals_brute_force_on_random_instances(seed):
    rng = np.random.default_rng(seed)
    pts = random_points(rng, int(rng.integers(2, 6)), int(rng.integers(1, 5)))
    fast = sum(min(t for t, _ in p) for p in pts)
    slow = sum(max(t for t, _ in p) for p in pts)
    for budget in np.linspace(fast - 0.1, slow + 0.1, 7):
        a = takt.allocate(pts, float(budget))
        b = brute(pts, float(budget))
        if b is None:
            assert a.status == "infeasible"
            assert sum(takt.ticks_up(pts[k][j][0]) for k, j in enumerate(a.choice)) > takt.budget_ticks(budget)
            continue
        assert a.status == "optimal"
        assert a.energy_j == pytest.approx(b[0], abs=len(pts) * 1e-6)
        assert a.time_s <= budget + 1e-12  # never over the takt


def test_a_binding_budget_picks_the_cheap_point_where_it_costs_least_time():
    # segment 0 saves 100 J for 0.1 s, segment 1 saves 10 J for the same 0.1 s: only one fits
    pts = [[(1.0, 300.0), (1.1, 200.0)], [(1.0, 300.0), (1.1, 290.0)]]
    a = takt.allocate(pts, 2.1)
    assert a.choice == (1, 0) and a.energy_j == pytest.approx(500.0)
    assert takt.allocate(pts, 2.2).choice == (1, 1)
    assert takt.allocate(pts, 2.0).choice == (0, 0)
    assert takt.allocate(pts, 1.999999).status == "infeasible"


def test_microseconds_round_up_so_a_choice_never_exceeds_the_budget():
    # 0.1000004 s is 100001 us rounded up: three of them do not fit 0.3000011 s (300002 us > 300001 us)
    pts = [[(0.1000004, 1.0)]] * 3
    assert takt.allocate(pts, 0.3000011).status == "infeasible"
    assert takt.allocate(pts, 0.300003).status == "optimal"


# -- the tables ----------------------------------------------------------------------------------
def segments(spec):
    """A segments table: spec[(segment, c_e, method)] = (status, time, energy)."""
    valid = {"velocity_tuned": ("ok",), "optimized": ("converged", "max_iterations", "stalled")}
    rows = [{"segment": s, "start": f"p{s}", "end": f"p{s + 1}", "c_e": ce, "method": m, "status": st,
             "valid": st in valid[m], "travel_time_s": t, "electrical_energy_j": e}
            for (s, ce, m), (st, t, e) in spec.items()]
    return pd.DataFrame(rows)


def station(approach=1.0, process=2.0, fixed=3.0, failed=0):
    return pd.DataFrame([{"approach_depart_time_s": approach, "approach_depart_failed": failed,
                          "process_time_s": process, "fixed_time_s": fixed}])


SPEC = {  # two segments, weights 0 and 1e-8; segment 1's optimisation at 1e-8 fell back
    (0, 0.0, "velocity_tuned"): ("ok", 1.2, 400.0), (0, 0.0, "optimized"): ("converged", 1.0, 380.0),
    (0, 1e-8, "velocity_tuned"): ("ok", 1.5, 300.0), (0, 1e-8, "optimized"): ("converged", 1.4, 250.0),
    (1, 0.0, "velocity_tuned"): ("ok", 0.9, 200.0), (1, 0.0, "optimized"): ("converged", 0.8, 210.0),
    (1, 1e-8, "velocity_tuned"): ("ok", 1.1, 150.0), (1, 1e-8, "optimized"): ("fallback", 1.1, 150.0),
}


def test_fronts_keep_only_pareto_optimal_verified_motions():
    f = takt.fronts_table(segments(SPEC | {(0, 2e-8, "optimized"): ("failed", 0.5, 1.0)}))
    assert list(f.columns) == columns.TAKT_FRONTS.names
    on = {(r.segment, r.c_e, r.method) for r in f.itertuples() if r.on_front}
    # seg 0: tuned at 0 (1.2 s, 400 J) is dominated by optimised at 0; tuned 1e-8 (1.5, 300) by optimised 1e-8
    assert on == {(0, 0.0, "optimized"), (0, 1e-8, "optimized"),
                  (1, 0.0, "optimized"), (1, 0.0, "velocity_tuned"), (1, 1e-8, "velocity_tuned")}
    assert not f[(f["status"] == "failed") | (f["status"] == "fallback")]["candidate"].any()


def test_takt_table_allocation_against_single_weights_and_chosen_on_front():
    f = takt.fronts_table(segments(SPEC))
    fixed = 6.0
    # takt 8.4 s: travel budget 2.4 s. Allocation: seg0 optimised 1e-8 (1.4 s, 250 J) + seg1 optimised 0
    # (0.8 s... 210 J) = 2.2 s, 460 J, or seg1 tuned 0 (0.9 s, 200 J) = 2.3 s, 450 J: the latter.
    # Single weight optimised: c_e 0: 1.8 s, 590 J; 1e-8: 1.4 + 1.1 (fallback) = 2.5 s > 2.4: c_e 0.
    chosen, tab = takt.takt_table(f, station(), fixed + 2.4, "settings.process.takt_s")
    assert list(tab.columns) == columns.TAKT.names
    cyc = tab[tab["segment"] == -1].set_index("plan")
    assert cyc.loc["allocation", "status"] == "optimal"
    assert cyc.loc["allocation", "electrical_energy_j"] == pytest.approx(450.0)
    assert cyc.loc["allocation", "cycle_time_s"] == pytest.approx(8.3)
    assert cyc.loc["single_weight", "c_e"] == 0.0 and cyc.loc["single_weight", "electrical_energy_j"] == 590.0
    assert cyc.loc["velocity_tuned", "c_e"] == 0.0 and cyc.loc["velocity_tuned", "electrical_energy_j"] == 600.0
    assert cyc.loc["allocation", "saving_vs_single_weight_pct"] == pytest.approx(100 * (1 - 450 / 590))
    assert cyc["meets_takt"].all()
    seg = tab[(tab["plan"] == "allocation") & (tab["segment"] >= 0)]
    assert list(zip(seg["c_e"], seg["method"])) == [(1e-8, "optimized"), (0.0, "velocity_tuned")]
    assert chosen["chosen"].sum() == 2 and chosen[chosen["chosen"]]["on_front"].all()
    # a longer takt: the fallback weight fits, the single weight 1e-8 has 400 J (tuned motion on seg 1)
    _, tab = takt.takt_table(f, station(), fixed + 2.5, "x")
    cyc = tab[tab["segment"] == -1].set_index("plan")
    assert cyc.loc["single_weight", "c_e"] == 1e-8 and cyc.loc["single_weight", "electrical_energy_j"] == 400.0
    assert cyc.loc["allocation", "electrical_energy_j"] <= 400.0


def test_a_takt_that_cannot_be_met_is_reported_with_the_fastest_cycle():
    f = takt.fronts_table(segments(SPEC))
    _, tab = takt.takt_table(f, station(), 6.0 + 1.7, "config takt_targets")
    cyc = tab[tab["segment"] == -1].set_index("plan")
    assert (cyc["status"] == "infeasible").all() and not cyc["meets_takt"].any()
    assert cyc.loc["allocation", "cycle_time_s"] == pytest.approx(6.0 + 1.8)  # the fastest: 1.0 + 0.8
    assert cyc["saving_vs_single_weight_pct"].isna().all()
    assert "CANNOT MEET THE TAKT" in takt.format_takt("s", tab)


def test_missing_motions_or_moves_and_no_takt():
    spec = dict(SPEC)
    for k in [k for k in spec if k[0] == 1]:
        spec[k] = ("failed", np.nan, np.nan)
    _, tab = takt.takt_table(takt.fronts_table(segments(spec)), station(), 100.0, "x")
    assert (tab[tab["segment"] == -1]["status"] == "incomplete").all()
    _, tab = takt.takt_table(takt.fronts_table(segments(SPEC)), station(approach=np.nan), 100.0, "x")
    assert (tab["status"] == "incomplete").all()
    _, tab = takt.takt_table(takt.fronts_table(segments(SPEC)), station(), None, "none")
    assert (tab["status"] == "no_takt").all() and "no takt" in takt.format_takt("s", tab)


@pytest.mark.parametrize("seed", range(4))
def test_allocation_of_random_stations_beats_every_single_weight_that_meets_the_takt(seed):
    rng = np.random.default_rng(100 + seed)
    spec = {}
    for s in range(4):
        for ce in (0.0, 1e-8, 3e-8):
            for m in ("velocity_tuned", "optimized"):
                st = "ok" if m == "velocity_tuned" else str(rng.choice(["converged", "fallback", "stalled"]))
                spec[(s, ce, m)] = (st, float(rng.uniform(0.5, 2.0)), float(rng.uniform(50, 500)))
    f = takt.fronts_table(segments(spec))
    segs, _, pts = takt.front_points(f)
    for budget in (3.0, 4.5, 6.0):
        _, tab = takt.takt_table(f, station(), 6.0 + budget, "x")
        cyc = tab[tab["segment"] == -1].set_index("plan")
        b = brute(pts, budget)
        assert (cyc.loc["allocation", "status"] == "optimal") == (b is not None)
        if b is None:
            continue
        assert cyc.loc["allocation", "electrical_energy_j"] == pytest.approx(b[0], abs=1e-5)
        # brute force over all candidates (not just the fronts) gives the same: the fronts lose nothing
        cand = [list(zip(g["travel_time_s"], g["electrical_energy_j"]))
                for _, g in f[f["candidate"]].groupby("segment")]
        assert brute(cand, budget)[0] == pytest.approx(b[0], abs=1e-5)
        for plan in ("single_weight", "velocity_tuned"):
            if cyc.loc[plan, "meets_takt"]:
                assert cyc.loc["allocation", "electrical_energy_j"] <= cyc.loc[plan, "electrical_energy_j"] + 1e-5


def line_station(spec, approach=1.0, process=2.0, fixed=3.0):
    st = station(approach, process, fixed).assign(objective="paper", dynamics="drive model")
    rows = []
    for ce in sorted({k[1] for k in spec}):
        for m in ("velocity_tuned", "optimized"):
            rows.append(st.iloc[0].to_dict() | {"c_e": ce, "method": m, "complete": True, "cycle_travel_time_s": 2.0,
                                                "cycle_time_s": 8.0, "electrical_energy_j": 500.0})
    return pd.DataFrame(rows), takt.fronts_table(segments(spec))


def test_line_rows_at_takt_slack_bottleneck_and_one_second_either_way(tmp_path):
    a_st, a_fr = line_station(SPEC)  # fastest travel 1.8 s: fastest cycle 7.8 s
    slow = {k: (s, t + 0.5, e) for k, (s, t, e) in SPEC.items()}
    b_st, b_fr = line_station(slow, fixed=2.0)  # fastest travel 2.8 s: fastest cycle 7.8 s + ... = 7.8
    c_st, c_fr = line_station(SPEC, fixed=10.0)  # fastest cycle 14.8 s: cannot meet a 9 s takt
    line = {"name": "l", "takt_s": 9.0, "cycles_per_year": 1000}
    df = line_table(line, [("a", "base", a_st), ("b", "base", b_st), ("c", "base", c_st)], [a_fr, b_fr, c_fr])
    assert list(df.columns) == columns.LINE.names
    at = df[df["method"] == "at_takt"].set_index("station")
    assert at.loc["a", "slack_s"] == pytest.approx(9.0 - 7.8) and at.loc["b", "slack_s"] == pytest.approx(9.0 - 7.8 - 0.0)
    assert at.loc["c", "bottleneck"] and not at.loc["c", "meets_takt"] and at["bottleneck"].sum() == 1
    assert np.isnan(at.loc["c", "electrical_energy_kj"])
    fixed = takt.fixed_parts(a_st)
    for dt, col in ((-1.0, "takt_minus_1s_energy_kj"), (1.0, "takt_plus_1s_energy_kj"), (0.0, "electrical_energy_kj")):
        st, al, _ = takt.at_takt(a_fr, fixed, 9.0 + dt)
        want = al.energy_j / 1e3 if st == "optimal" else np.nan
        assert at.loc["a", col] == pytest.approx(want, nan_ok=True)
    assert at.loc["a", "takt_plus_1s_energy_kj"] <= at.loc["a", "electrical_energy_kj"] <= at.loc["a", "takt_minus_1s_energy_kj"]
    assert at.loc["a", "cycle_time_s"] <= 9.0 and at.loc["a", "takt_margin_s"] == pytest.approx(9.0 - at.loc["a", "cycle_time_s"])
    assert at.loc["a", "electrical_energy_kj"] <= at.loc["a", "single_weight_energy_kj"]
    # the weight rows are the line table of issue 13, unchanged
    assert len(df[df["method"] != "at_takt"]) == 12 and df[df["method"] != "at_takt"]["slack_s"].isna().all()
    from ecomotion.report.line import format_line

    text = format_line(line, df)
    assert "CANNOT MEET THE TAKT" in text and "takt -1 s" in text
    assert "the shortest takt the line can run at: 14.80 s" in text  # c's fastest cycle
    from ecomotion.report.figures import takt_energy_figure, takt_figure

    paths = takt_energy_figure(df, "line l", tmp_path / "energy") + takt_figure(df, "line l", tmp_path / "takt")
    assert sorted(p.name for p in paths) == ["energy.png", "energy.svg", "takt.png", "takt.svg"]
    assert "bottleneck" in (tmp_path / "energy.svg").read_text()
    from ecomotion.report import review

    html = review.review_page([], [review.LineReview("l", df, None, (tmp_path / "energy.png").read_bytes())])
    assert 'id="lines_at_takt"' in html and "energy at the takt of line l" in html
    part = html.split('id="lines_at_takt"')[1].split("</table>")[0]
    assert part.count("<tr") == 1 + 3 and part.count('class="bad"') >= 2  # c misses the takt and is the bottleneck
