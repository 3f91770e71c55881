"""Weld sequencing through the workflow (sequence.order optimise) on tiny_sequence: three studs in a row,
written out of order. Every pair job runs, the order is the exact optimum of the pairs' costs and puts
the studs in a row, steps (i)-(iii) run on it with the pairs' own paths, the report shows both orders,
and editing one weld reruns only the pairs that touch it, the order and the segments of the order.
"""

import itertools
import json

import numpy as np
import pandas as pd
import pytest
import yaml

from ecomotion.jobs.layout import PATHS
from runs import SEQUENCE_CONFIG, clone_run, counts, plan

pytestmark = pytest.mark.slow
WC = {"station": "tiny_sequence", "scenario": "base"}
NAMES = ["left", "right", "middle"]


def out(project, rule, key, **wc):
    return project / PATHS[rule][key].format(**WC, **wc)


def test_the_order_is_the_optimum_of_the_pair_costs(sequence_run):
    pairs = pd.read_parquet(out(sequence_run, "order_welds", "pairs"))
    assert len(pairs) == 4 * 3 and (pairs.status == "ok").all()  # every ordered pair, home included
    cost = {(r.origin, r.target): r.cost_s for r in pairs.itertuples()}
    tours = {order: sum(cost[m] for m in zip(("home", *order), (*order, "home")))
             for order in itertools.permutations(NAMES)}
    best = min(tours.values())
    record = json.loads(out(sequence_run, "order_welds", "order").read_text())
    assert record["status"] == "optimal"
    assert record["cost_s"] == pytest.approx(best, abs=1e-5)
    assert record["order"] in (["left", "middle", "right"], ["right", "middle", "left"])  # in a row
    assert record["given_cost_s"] == pytest.approx(tours[tuple(NAMES)], abs=1e-9)
    assert record["cost_s"] < record["given_cost_s"]
    orders = pd.read_parquet(out(sequence_run, "order_welds", "orders")).set_index("order")
    assert orders.loc["optimised", "saving_s"] == pytest.approx(record["given_cost_s"] - record["cost_s"])
    assert orders.loc["given", "welds"] == "left right middle"


def test_the_station_runs_on_the_optimised_order_with_the_pairs_paths(sequence_run):
    record = json.loads(out(sequence_run, "order_welds", "order").read_text())
    ends = record["segments"]
    assert len(ends) == 4 and ends[0][0] == "home" and ends[-1][1] == "home"
    for k, (a, b) in enumerate(ends):
        seg = pd.read_parquet(out(sequence_run, "order_path", "path", segment=f"seg{k:02d}"))
        pair = pd.read_parquet(out(sequence_run, "sweep_pair", "path", origin=a, target=b))
        assert np.array_equal(seg.to_numpy(), pair.to_numpy())
    segments = pd.read_parquet(out(sequence_run, "report_station", "segments"))
    tuned = segments[segments.method == "velocity_tuned"].sort_values("segment")
    assert list(zip(tuned.start, tuned.end)) == [tuple(e) for e in ends]
    assert (tuned.status == "ok").all()
    # step (ii) on the order at the pairs' weight (0) is the order's cost: the same motions
    assert tuned.travel_time_s.sum() == pytest.approx(record["cost_s"], abs=1e-5)
    optimized = segments[segments.method == "optimized"]
    assert optimized.valid.all() and optimized.travel_time_s.sum() <= tuned.travel_time_s.sum()
    text = out(sequence_run, "report_station", "comparison").read_text()
    assert "given: home left right middle home" in text
    assert f"optimised: home {' '.join(record['order'])} home" in text
    page = out(sequence_run, "page_station", "html").read_text()  # the review report's station page
    assert "Weld order" in page and "left right middle" in page and " ".join(record["order"]) in page


def test_editing_one_weld_reruns_only_its_pairs_and_the_order(sequence_run, tmp_path):
    p = clone_run(sequence_run, tmp_path / "p")
    f = p / "stations/tiny_sequence/station.yaml"
    raw = yaml.safe_load(f.read_text())
    raw["welds"][2]["tcp"]["xyz"][1] = 0.05  # move the middle stud by 5 cm
    f.write_text(yaml.safe_dump(raw, sort_keys=False))
    jobs = plan(p, configfiles=(SEQUENCE_CONFIG,))
    touched = {(j.origin, j.target) for j in jobs if j.rule == "sweep_pair"}
    assert touched == {(a, b) for a in ["home", *NAMES] for b in ["home", *NAMES]
                       if a != b and "middle" in (a, b)}
    n = counts(jobs)
    assert n["order_welds"] == 1 and n["sweep_pair"] == 6


def test_a_cyclic_precedence_is_refused_before_any_job(sequence_run, tmp_path):
    import subprocess
    import sys

    p = clone_run(sequence_run, tmp_path / "p")
    f = p / "stations/tiny_sequence/station.yaml"
    raw = yaml.safe_load(f.read_text())
    raw["settings"]["sequence"]["precedence"] = [["left", "right"], ["right", "left"]]
    f.write_text(yaml.safe_dump(raw, sort_keys=False))
    r = subprocess.run([sys.executable, "-m", "snakemake", "-n", "--cores", "1", "--configfile", SEQUENCE_CONFIG],
                       cwd=p, capture_output=True, text=True)
    assert r.returncode != 0
    lines = [ln for ln in (r.stdout + r.stderr).splitlines() if ln.startswith("ecomotion:")]
    assert len(lines) == 1 and "settings.sequence.precedence" in lines[0] and "station.yaml" in lines[0]
    assert "cycle: left before right before left" in lines[0]
