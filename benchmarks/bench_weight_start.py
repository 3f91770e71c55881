"""Step (iii) from the neighbouring weight's optimum against from its own velocity-tuned motion (issue 28, part 2).

For every segment of a finished run's station, runs the ``solve_ocp`` job's step (iii) (``steps.optimize.
ocp_step``, the job's own parameters) twice in this process, one after the other: from the velocity-tuned
motion at ``--ce`` (what the workflow does) and from the optimised motion the run wrote at ``--from-ce``
(a warm start across weights). Writes nothing; prints per segment both objectives, their difference, the
accepted steps, solver iterations and solve times, then the totals. Run from a project whose results hold
both weights (``--project``, default this one), e.g. after ``make run``:

    python benchmarks/bench_weight_start.py --station stud_welding --ce 1e-8 --from-ce 1e-9

``--segments 0 1 2`` runs only those; ``--csv FILE`` writes the rows too. No assertions.
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "workflow"))


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--project", default=str(ROOT), help="the project folder whose results/ has the run")
    ap.add_argument("--station", default="stud_welding")
    ap.add_argument("--scenario", default="base")
    ap.add_argument("--ce", required=True, help="the weight solved, as the run labels it (1e-08 or 1e-8)")
    ap.add_argument("--from-ce", required=True, help="the neighbouring weight whose optimum is the start")
    ap.add_argument("--segments", type=int, nargs="*", default=None)
    ap.add_argument("--csv", default=None)
    a = ap.parse_args(argv)
    os.chdir(a.project)
    os.environ.setdefault("OMP_NUM_THREADS", "1")  # as in a job (Snakemake sets it to the job's threads)

    from ecomotion.dynamics.objective import evaluate
    from ecomotion.jobs.layout import CACHE_DIR, ce_label
    from ecomotion.station.cycle import segment_id
    from ecomotion.jobs.standalone import standalone
    from ecomotion.ocp import OcpSettings
    from ecomotion.results.io import read_trajectory
    from ecomotion.station.build import load_cell
    from ecomotion.steps.optimize import ocp_step

    ce, src = float(a.ce), float(a.from_ce)
    print(f"{a.station}/{a.scenario}: step (iii) at c_e = {ce:g}, from its velocity-tuned motion (tuned) and from "
          f"the optimum at c_e = {src:g} (neighbour)")
    print(f"{'seg':>4} {'J tuned start':>13} {'J nb start':>10} {'J from tuned':>12} {'J from nb':>10} {'diff':>8} "
          f"{'acc':>7} {'its':>9} {'solve s':>13} {'status nb':>10}")
    rows = []
    tuned_dir = Path("results") / a.station / a.scenario / "tune_velocity"
    count = len(list(tuned_dir.glob("seg*")))
    if not count:
        ap.error(f"{tuned_dir.resolve()}: no velocity-tuned segments (run the station first)")
    for k in range(1, count + 1):
        if a.segments is not None and k - 1 not in a.segments:
            continue
        inp, out, params, _ = standalone("solve_ocp", ["--station", a.station, "--scenario", a.scenario,
                                                       "--segment", segment_id(k - 1), "--ce", str(ce)])
        p = params.ocp
        st = load_cell(p["geometry"], p["clearance_m"], CACHE_DIR, p["drives"], p["objective"], p["torque_rate"])
        tuned, tmeta = read_trajectory(inp.trajectory)
        nb, nmeta = read_trajectory(out.trajectory.replace(f"ce{ce_label(ce)}", f"ce{ce_label(src)}"))
        if tuned is None or tmeta.get("status") != "ok" or nb is None:
            print(f"{k - 1:4d}  (no verified start: tuned {tmeta.get('status')}, neighbour {nmeta.get('status')})")
            continue
        res = {}
        for name, start in (("tuned", tuned), ("nb", nb)):
            _, _, row = ocp_step(st, p["segment"], start, p["c_e"], p["N"], p["cache_dir"], OcpSettings(**p["settings"]))
            res[name] = row
        t, n = res["tuned"], res["nb"]
        J0 = evaluate(tuned, st.objective(p["c_e"])).objective
        r = {"segment": k - 1, "J_tuned_start": J0, "J_nb_start": n["start_objective"], "J_from_tuned": t["objective"],
             "J_from_nb": n["objective"], "diff_pct": 100 * (n["objective"] / t["objective"] - 1),
             "status_tuned": t["status"], "status_nb": n["status"], "accepted_tuned": t["iterations"],
             "accepted_nb": n["iterations"], "its_tuned": t["solver_iterations"], "its_nb": n["solver_iterations"],
             "solve_tuned_s": t["solve_time_s"], "solve_nb_s": n["solve_time_s"]}
        rows.append(r)
        print(f"{r['segment']:4d} {J0:13.5f} {r['J_nb_start']:10.5f} {r['J_from_tuned']:12.5f} {r['J_from_nb']:10.5f} "
              f"{r['diff_pct']:+7.2f}% {t['iterations']:3d}/{n['iterations']:<3d} {t['solver_iterations']:4d}/"
              f"{n['solver_iterations']:<4d} {t['solve_time_s']:6.2f}/{n['solve_time_s']:<6.2f} {n['status']:>10}",
              flush=True)
    if not rows:
        return
    tot = {key: sum(r[key] for r in rows) for key in ("J_from_tuned", "J_from_nb", "its_tuned", "its_nb",
                                                        "solve_tuned_s", "solve_nb_s")}
    worse = sum(r["diff_pct"] > 0.1 for r in rows)
    better = sum(r["diff_pct"] < -0.1 for r in rows)
    print(f"{len(rows)} segments: J summed {tot['J_from_tuned']:.5f} (from tuned) / {tot['J_from_nb']:.5f} (from the "
          f"neighbour), {100 * (tot['J_from_nb'] / tot['J_from_tuned'] - 1):+.3f} %; {worse} segments more than 0.1 % "
          f"worse from the neighbour, {better} more than 0.1 % better; solver iterations {tot['its_tuned']} / "
          f"{tot['its_nb']}; solve time {tot['solve_tuned_s']:.1f} / {tot['solve_nb_s']:.1f} s "
          f"(ratio {tot['solve_nb_s'] / tot['solve_tuned_s']:.3f}); "
          f"statuses from the neighbour: {sorted({r['status_nb'] for r in rows})}")
    if a.csv:
        import csv

        with open(a.csv, "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=list(rows[0]))
            w.writeheader()
            w.writerows(rows)


if __name__ == "__main__":
    main()
