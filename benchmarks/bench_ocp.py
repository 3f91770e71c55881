"""Benchmark and check step (iii) on every segment of a station: objective, convergence, speed, wrist motion.

Starts from the velocity-tuned trajectories of a finished run (``results/<station>/<scenario>/
tune_velocity``; run ``snakemake --cores 2 results/<station>/<scenario>/tuning_summary.parquet`` first),
runs the trust-region iteration in this process and prints one line per segment and weight, then the
station totals. The station's settings (drive model, objective, step (iii)'s settings.optimization) are
the scenario's, read from the run's ``prepare_station/station.json`` (``--scenario electrical --ce 1e-3``:
c_el = 1e-3 s/J). No assertions. Optional comparisons, each printed as its own table:

* ``--reference``: a long run of the same method (10 times the budget of accepted steps, relative
  tolerance 1e-7) from the same start; the difference of the objectives in %.
* ``--free``: the optimum without any clearance constraint (joint limits only); where it is itself
  collision free (certified), the difference of the result to it in %.
* ``--polish``: from the result, the same iteration without regularisation; how much the
  regularisation moved the user's J (the nearest local optimum of J alone) in %.
* ``--from-results``: the run's own step (iii) results (``solve_ocp/``) instead of solving here; with
  ``--polish``, the regularisation's bias on the motions the run wrote.
* ``--method sqp``: casadi's sqpmethod (QP solver ``--qpsol``) instead of IPOPT.
* ``--method fatrop``: fatrop on the stage layout (ecomotion/ocp/fatrop.py), IPOPT where it fails (the
  column ``fb`` counts those subproblems; ``--no-fallback``: the failure is a rejected step instead).
* ``--csv FILE``: the per-segment rows also as CSV (to compare two methods' runs, ``benchmarks/compare_ocp.py``).

The columns ``wall s`` and ``cpu s`` are the iteration's wall and process CPU time (the CPU time is the
one to compare when the machine is shared).

    python benchmarks/bench_ocp.py --station stud_welding --ce 1e-8 0 --reference --free --polish
    python benchmarks/bench_ocp.py --station stud_welding --ce 1e-8 0 --method sqp --qpsol osqp --set max_rejections=2
"""

from __future__ import annotations

import argparse
import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "workflow"))

from ecomotion.station.build import load_prepared  # noqa: E402
from ecomotion.geometry.certificate import certify_trajectory  # noqa: E402
from ecomotion.results.io import read_trajectory  # noqa: E402
from ecomotion.jobs.layout import ce_label  # noqa: E402
from ecomotion.station.schema import station_path
from ecomotion.ocp import OcpSettings, cached_solver, optimize  # noqa: E402
from ecomotion.jobs.params import settings_of  # noqa: E402
from ecomotion.ocp.trust_region import problem_for, regularized, solver_options  # noqa: E402
from ecomotion.dynamics.wrist import direction_reversals, joint_travel  # noqa: E402
from ecomotion.station.check import load_station  # noqa: E402
from ecomotion.station.station import segments
from ecomotion.dynamics.objective import evaluate  # noqa: E402
from ecomotion.dynamics.friction import exact_torques  # noqa: E402
from ecomotion.acceptance.retime import required_stretch  # noqa: E402

WRIST = (3, 4, 5)


def print_wrist(pairs, qd_max: np.ndarray, prefix: str = "") -> None:
    """Wrist travel and reversals summed over (start, result) trajectory pairs, with the report's measures."""
    travel = [sum(joint_travel(tr) for tr in side) for side in zip(*pairs)]
    revs = [sum(direction_reversals(tr) for tr in side) for side in zip(*pairs)]
    for j in WRIST if len(qd_max) == 6 else ():
        t0, t1 = travel[0][j], travel[1][j]
        print(f"  {prefix}joint {j + 1}: reversals {revs[0][j]} -> {revs[1][j]}, "
              f"travel {t0:.2f} -> {t1:.2f} rad ({100 * (t1 / t0 - 1):+.1f} %)  (the report's measures)")


def _written_result(res_dir: Path, k: int, ce: float, start, obj):
    """Step (iii)'s result as the run wrote it (its trajectory and summary), shaped like optimize's."""
    import pandas as pd
    from types import SimpleNamespace

    base = res_dir / "solve_ocp" / f"seg{k:02d}" / f"ce{ce_label(ce)}"
    traj, _ = read_trajectory(base.parent / f"{base.name}.parquet")  # not with_suffix: ce0.001 has a dot
    if traj is None:
        return None
    s = pd.read_parquet(base.parent / f"{base.name}_summary.parquet").iloc[0]
    return SimpleNamespace(trajectory=traj, objective=evaluate(traj, obj).objective,
                           start_objective=evaluate(start, obj).objective, status=str(s["status"]),
                           iterations=int(s["iterations"]), rejected=int(s["rejected"]),
                           solver_iterations=int(s["solver_iterations"]))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--station", default="stud_welding")
    ap.add_argument("--scenario", default="base")
    ap.add_argument("--results", default=None, help="results folder (default results/<station>/<scenario>)")
    ap.add_argument("--ce", type=float, nargs="+", default=[1e-8])
    ap.add_argument("--segments", type=int, nargs="*", default=None)
    ap.add_argument("--method", nargs="+", default=["ipopt"], choices=("ipopt", "sqp", "fatrop"),
                    help="one or more: each segment is solved by each method in turn (the same load), then compared")
    ap.add_argument("--no-fallback", action="store_true", help="fatrop: no IPOPT where fatrop fails")
    ap.add_argument("--fatrop", nargs="*", default=[], metavar="KEY=VALUE", help="fatrop options, e.g. mu_init=1e-2")
    ap.add_argument("--csv", default=None, help="write the per-segment rows to this CSV file too")
    ap.add_argument("--qpsol", default="osqp")
    ap.add_argument("--trust-region", default="geometric", choices=("geometric", "paper"))
    ap.add_argument("--reference", action="store_true")
    ap.add_argument("--free", action="store_true")
    ap.add_argument("--polish", action="store_true")
    ap.add_argument("--from-results", action="store_true",
                    help="take step (iii)'s result from the run (solve_ocp/) instead of solving it here "
                         "(with --polish: the regularisation's bias on the run's own motions)")
    ap.add_argument("--cache", default=str(ROOT / "results" / ".cache"))
    ap.add_argument("--set", nargs="*", default=[], metavar="KEY=VALUE",
                    help="OcpSettings overrides, e.g. max_rejections=2 rel_tol=1e-5")
    a = ap.parse_args()
    res_dir = Path(a.results) if a.results else ROOT / "results" / a.station / a.scenario
    prepared = res_dir / "prepare_station" / "station.json"  # the scenario's settings (drives, objective)
    st = load_prepared(prepared) if prepared.is_file() else load_station(station_path(ROOT / "stations", a.station))
    # step (iii)'s settings as the workflow's jobs get them: the scenario's settings.optimization over the defaults
    defaults = settings_of(st.settings.optimization)
    cm, r = st.collision_model(), st.robot
    over = {}
    for kv in a.set:
        key, value = kv.split("=", 1)
        kind = type(OcpSettings.__dataclass_fields__[key].default)
        over[key] = value == "True" if kind is bool else kind(value)
    methods = {}
    for m in a.method:
        settings = OcpSettings(**{**defaults, "method": m, "trust_region": a.trust_region, **over})
        options = solver_options(settings)
        if m == "sqp":
            options = {"qpsol": a.qpsol, "max_iter": 100}
        if m == "fatrop":
            fo = {}
            for kv in a.fatrop:
                key, value = kv.split("=", 1)
                fo[key] = int(value) if value.isdigit() else float(value) if value[0].isdigit() else value
            options |= {"options": fo, "fallback": not a.no_fallback}
        methods[m] = (settings, options)
    settings, options = methods[a.method[0]]  # the comparisons' (--reference, --free, --polish)
    segs = a.segments if a.segments is not None else [sg.index for sg in segments(st)]
    print(f"{a.station}/{a.scenario}: step (iii), method {' '.join(a.method)}{' / ' + a.qpsol if 'sqp' in a.method else ''}, "
          f"trust region {a.trust_region}, N = {st.settings.N}")
    head = (f"{'seg':>4} {'method':>6} {'c_e':>7} {'J tuned':>9} {'J opt':>9} {'change':>8} {'status':>15} {'acc':>4} {'rej':>4} "
            f"{'its':>5} {'wall s':>7} {'cpu s':>7} {'fb':>3} {'stretch':>8}")
    csv_rows, compare = [], {}
    extra = {"reference": [], "free": [], "polish": []}
    totals = {}
    for ce in a.ce:
        obj = st.objective(ce)
        print(head)
        rows = []
        for k in segs:
            start, _ = read_trajectory(res_dir / "tune_velocity" / f"seg{k:02d}" / f"ce{ce_label(ce)}.parquet")
            if start is None:
                print(f"{k:4d} {ce:7.0e}  (no verified velocity-tuned trajectory)")
                continue
            first = None
            for m, (ms, mo) in methods.items():
                solver = cached_solver(r.model, problem_for(r, start.n_phases, start.N, ms, obj), cache_dir=a.cache,
                                       method=m, options=mo)
                t0, c0 = time.perf_counter(), time.process_time()
                if a.from_results:
                    res = _written_result(res_dir, k, ce, start, obj)
                    if res is None:
                        print(f"{k:4d} {ce:7.0e}  (no optimised trajectory written)")
                        break
                else:
                    res = optimize(solver, cm, start, obj, ms)
                wall, cpu = time.perf_counter() - t0, time.process_time() - c0
                # as the job checks it: the torques of the exact friction (the NLP's is smooth)
                lam = required_stretch(r.model, exact_torques(r.model, res.trajectory, r.friction), r.qd_max, r.u_max,
                                       friction=r.friction, rate=r.torque_rate)
                J0, J = res.start_objective, res.objective
                fb = getattr(res, "ipopt_fallbacks", 0)
                print(f"{k:4d} {m:>6} {ce:7.0e} {J0:9.5f} {J:9.5f} {100 * (J / J0 - 1):7.2f}% {res.status:>15} "
                      f"{res.iterations:4d} {res.rejected:4d} {res.solver_iterations:5d} {wall:7.2f} {cpu:7.2f} "
                      f"{fb:3d} {lam:8.5f}", flush=True)
                compare.setdefault((k, ce), {})[m] = (J, res.status, res.iterations, res.rejected,
                                                      res.solver_iterations, wall, cpu, fb)
                csv_rows.append({"segment": k, "c_e": ce, "method": m, "J_tuned": J0, "J": J, "status": res.status,
                                 "accepted": res.iterations, "rejected": res.rejected, "solver_iterations":
                                 res.solver_iterations, "wall_s": wall, "cpu_s": cpu, "fallbacks": fb, "stretch": lam})
                if a.csv:
                    import pandas as pd

                    pd.DataFrame(csv_rows).to_csv(a.csv, index=False)
                if first is None:
                    first = (solver, res, J)
            if first is None:
                continue
            solver, res, J = first
            rows.append((k, start, res))
            if a.reference:
                long = optimize(solver, cm, start, obj, replace(settings, max_iterations=10 * settings.max_iterations,
                                                                rel_tol=1e-7, step_tol=1e-7))
                extra["reference"].append((k, ce, J, long.objective, long.status, long.iterations))
            if a.free:
                lb = np.tile(r.q_lower, (len(start.q), 1))
                ub = np.tile(r.q_upper, (len(start.q), 1))
                lb[[0, -1]] = ub[[0, -1]] = start.q[[0, -1]]
                reg_obj, reg_kw = regularized(obj, solver.problem, settings)
                free = solver.solve(start, lb, ub, reg_obj, **reg_kw)
                ok = free.converged and certify_trajectory(cm, free.trajectory).ok
                extra["free"].append((k, ce, J, evaluate(free.trajectory, obj).objective if free.converged else np.nan,
                                      ok))
            if a.polish:
                plain = replace(settings, regularization=0.0, velocity_regularization=0.0,
                                acceleration_regularization=0.0, travel_regularization=0.0)
                ps = cached_solver(r.model, problem_for(r, start.n_phases, start.N, plain, obj), cache_dir=a.cache,
                                   method=a.method[0], options=options)
                pol = optimize(ps, cm, res.trajectory, obj, plain, turns_of=start)  # the wrist keeps the tuned turns
                extra["polish"].append((k, ce, J, pol.objective, pol.status, start, pol.trajectory))
        tt = sum(x[1].duration for x in rows), sum(x[2].trajectory.duration for x in rows)
        ee = sum(evaluate(x[1], obj).energy_nm2s for x in rows), sum(evaluate(x[2].trajectory, obj).energy_nm2s
                                                                    for x in rows)
        totals[ce] = (tt, ee, rows)
        stat = {}
        for _, _, res in rows:
            stat[res.status] = stat.get(res.status, 0) + 1
        print(f"c_e = {ce:g}: travel {tt[0]:.3f} s -> {tt[1]:.3f} s ({100 * (tt[1] / tt[0] - 1):+.1f} %), "
              f"energy {100 * ee[1] / ee[0]:.1f} % of velocity tuned; statuses {stat}")
        print_wrist([(st0, x.trajectory) for _, st0, x in rows], r.qd_max)
        print()
    if extra["reference"]:
        print("long reference run (10x the budget of accepted steps, rel_tol 1e-7) from the same start:")
        print(f"{'seg':>4} {'c_e':>7} {'J':>9} {'J ref':>9} {'diff':>8} {'ref status':>15} {'ref acc':>7}")
        for k, ce, J, Jr, s, it in extra["reference"]:
            print(f"{k:4d} {ce:7.0e} {J:9.5f} {Jr:9.5f} {100 * (J / Jr - 1):7.3f}% {s:>15} {it:7d}")
    if extra["free"]:
        print("optimum without clearance constraints (joint limits only); certified where collision free:")
        for k, ce, J, Jf, ok in extra["free"]:
            print(f"{k:4d} {ce:7.0e} J {J:9.5f}  free {Jf:9.5f}  free certified {ok!s:5}"
                  + (f"  diff {100 * (J / Jf - 1):7.3f}%" if ok else ""))
    if extra["polish"]:
        print("the regularisation's effect: the same iteration without it, from the result:")
        for k, ce, J, Jp, s, _, _ in extra["polish"]:
            print(f"{k:4d} {ce:7.0e} J {J:9.5f} -> {Jp:9.5f} ({100 * (J / Jp - 1):+.3f} % above J alone's optimum) {s}")
        for ce in a.ce:
            tot = [x for x in extra["polish"] if x[1] == ce]
            J, Jp = sum(x[2] for x in tot), sum(x[3] for x in tot)
            print(f"c_e = {ce:g}: sum J {J:.5f}, without regularisation {Jp:.5f} ({100 * (J / Jp - 1):+.3f} %)")
            print_wrist([(x[5], x[6]) for x in tot], r.qd_max, "without regularisation, ")

    if len(methods) > 1:
        print_comparison(compare, list(methods))


def print_comparison(compare: dict, names: list) -> None:
    """Each method against the first, per segment and weight: the objective, steps, CPU and wall ratios."""
    base = names[0]
    for m in names[1:]:
        print(f"{m} against {base} (J: relative difference; cpu, wall: {m} / {base}):")
        print(f"{'seg':>4} {'c_e':>7} {'J ' + base:>10} {'J ' + m:>10} {'dJ %':>8} {'status':>23} {'acc':>7} "
              f"{'rej':>7} {'its':>11} {'cpu':>15} {'ratio':>6} {'wall':>15} {'ratio':>6} {'fb':>3}")
        tot = np.zeros(4)
        worst = 0.0
        for (k, ce), d in compare.items():
            if base not in d or m not in d:
                continue
            b, x = d[base], d[m]
            dj = 100 * (x[0] / b[0] - 1)
            worst = max(worst, abs(dj))
            tot += [b[6], x[6], b[5], x[5]]
            print(f"{k:4d} {ce:7.0e} {b[0]:10.6f} {x[0]:10.6f} {dj:8.4f} {b[1][:11]:>11}/{x[1][:11]:<11} "
                  f"{b[2]:3d}/{x[2]:<3d} {b[3]:3d}/{x[3]:<3d} {b[4]:5d}/{x[4]:<5d} {b[6]:7.2f}/{x[6]:<7.2f} "
                  f"{x[6] / b[6]:6.3f} {b[5]:7.2f}/{x[5]:<7.2f} {x[5] / b[5]:6.3f} {x[7]:3d}")
        print(f"all: cpu {tot[0]:.1f} s / {tot[1]:.1f} s = {tot[1] / tot[0]:.3f}, wall {tot[2]:.1f} s / {tot[3]:.1f} s "
              f"= {tot[3] / tot[2]:.3f}; largest |dJ| {worst:.4f} %")


if __name__ == "__main__":
    main()
