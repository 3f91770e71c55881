"""Dense, independent check of every segment trajectory a run wrote: clearance every 1 mm, limits every 1 ms.

    python benchmarks/dense_segments.py --station stud_welding [--scenario base] [--step-mm 1] [--config ...]
    python benchmarks/dense_segments.py --station stud_welding --takt   # the allocation's chosen motions only

For every ``tune_velocity`` and ``solve_ocp`` trajectory under ``results/<station>/<scenario>/``:
the clearance sampled so finely that no robot or tool point moves more than ``step`` between two
samples (tests/dense_clearance.py: its own crude lever arm, not the certificate's bound; the whole
tool to its tip, the station's derived self pairs), the velocities and torques re-evaluated with
pinocchio's RNEA and the scenario's drive model every 1 ms (ecomotion.acceptance.measure), the joint
positions against their limits at the same samples, and, where the scenario has a torque-rate limit, the
rate of the gearbox torque profile recomputed here: the link-side torque of every interval by pinocchio's
RNEA of the arm without its drives (rotor inertia and friction left out, not the written torques minus
them), the holding torques at rest, their slopes against rho. The station is read with the scenario's
overrides from the config (its scenarios). Prints one line per trajectory and the extremes; no assertions.

With ``--takt``: exactly the motions the station's allocation at takt chose (report/takt.parquet, plan
``allocation``: one per segment, optimised, velocity tuned or time bounded, read from its own job's file), so
that what export_takt plays back is checked motion by motion; a segment without a chosen motion is named.
"""

import argparse
import sys
from pathlib import Path

import numpy as np
import pandas as pd

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))
sys.path.insert(0, str(ROOT / "workflow"))

import pinocchio as pin  # noqa: E402

from dense_clearance import dense_trajectory_clearance  # noqa: E402
from ecomotion.acceptance.measure import dense_limit_ratios  # noqa: E402
from ecomotion.jobs.config import read_config  # noqa: E402
from ecomotion.jobs.layout import ce_label  # noqa: E402
from ecomotion.report.takt_points import bound_label  # noqa: E402
from ecomotion.results.io import read_trajectory  # noqa: E402
from ecomotion.station.schema import station_path  # noqa: E402
from ecomotion.station.cell import split_name  # noqa: E402
from ecomotion.station.check import load_station  # noqa: E402


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--station", required=True)
    ap.add_argument("--scenario", default="base")
    ap.add_argument("--step-mm", type=float, default=1.0)
    ap.add_argument("--config", default=str(ROOT / "config" / "config.yaml"))
    ap.add_argument("--takt", action="store_true", help="only the motions the allocation at takt chose")
    a = ap.parse_args(argv)
    overrides = read_config(a.config)["scenarios"].get(a.scenario, {})
    st = load_station(station_path(ROOT / "stations", a.station), overrides, split_name(a.station)[1])  # a cell's robot
    cm, r = st.collision_model(), st.robot
    res = ROOT / "results" / a.station / a.scenario
    worst = {"clearance": np.inf, "torque": 0.0, "velocity": 0.0, "position": -np.inf, "rate": 0.0}
    count = 0
    for f in takt_files(res) if a.takt else station_files(res):
        traj, meta = read_trajectory(f)
        if traj is None:
            print(f"{f.relative_to(res)}: no trajectory ({meta.get('status')})")
            continue
        d = dense_trajectory_clearance(cm, traj, step_m=a.step_mm * 1e-3)
        lim = dense_limit_ratios(r.model, traj, r.qd_max, r.u_max, friction=r.friction)
        t = np.arange(0.0, traj.duration, 1e-3)
        q = traj.sample(np.append(t, traj.duration))[0]
        over = float(np.max(np.maximum(q - r.q_upper, r.q_lower - q)))
        rate = rate_ratio(r, traj) if r.torque_rate is not None else float("nan")
        count += 1
        worst["rate"] = max(worst["rate"], rate) if np.isfinite(rate) else worst["rate"]
        worst["clearance"] = min(worst["clearance"], d.min_clearance_m)
        worst["torque"] = max(worst["torque"], lim["torque_ratio"])
        worst["velocity"] = max(worst["velocity"], lim["velocity_ratio"])
        worst["position"] = max(worst["position"], over)
        print(f"{f.relative_to(res)}: clearance {d.min_clearance_m * 1e3:7.3f} mm ({d.samples} samples), "
              f"torque {lim['torque_ratio']:.5f}, velocity {lim['velocity_ratio']:.5f}, rate {rate:.5f}, "
              f"position beyond a limit {over:+.2e} rad", flush=True)
    print(f"{count} trajectories; d_c {cm.d_c * 1e3:.1f} mm; smallest dense clearance {worst['clearance'] * 1e3:.3f} mm; "
          f"largest torque ratio {worst['torque']:.5f}, velocity ratio {worst['velocity']:.5f}, "
          f"gearbox torque rate ratio {worst['rate']:.5f}; largest position beyond a limit {worst['position']:+.2e} rad"
          f"; dynamics: {r.dynamics}")


def station_files(res: Path) -> list[Path]:
    """Every velocity-tuned, optimised and time-bounded trajectory of a station run."""
    return [f for f in sorted([*res.glob("*/seg*/ce*.parquet"), *res.glob("solve_takt/seg*/t*.parquet")])
            if not f.name.endswith(("_summary.parquet", "_iterations.parquet"))
            and f.parent.parent.name in ("tune_velocity", "solve_ocp", "solve_takt")]


def takt_files(res: Path) -> list[Path]:
    """The trajectory file of every segment motion of the allocation at takt (report/takt.parquet)."""
    df = pd.read_parquet(res / "report" / "takt.parquet")
    rows = df[(df["plan"] == "allocation") & (df["segment"] >= 0)].sort_values("segment")
    cycle = df[(df["plan"] == "allocation") & (df["segment"] < 0)]
    print(f"allocation: {cycle['status'].iloc[0]}, cycle {cycle['cycle_time_s'].iloc[0]:.3f} s at takt "
          f"{cycle['takt_s'].iloc[0]:.3f} s; {len(rows)} segment motions")
    folder = {"optimized": "solve_ocp", "velocity_tuned": "tune_velocity", "time_bounded": "solve_takt"}
    out = []
    for r in rows.to_dict("records"):
        seg = f"seg{int(r['segment']):02d}"
        name = (f"t{bound_label(r['time_bound_s'])}" if r["method"] == "time_bounded" else f"ce{ce_label(r['c_e'])}")
        out.append(res / folder[r["method"]] / seg / f"{name}.parquet")
    return out


def rate_ratio(robot, traj) -> float:
    """The largest |slope| / rho of the gearbox torque profile, computed here from the motion alone."""
    rigid = pin.Model(robot.model)
    rigid.armature = np.zeros(rigid.nv)
    data = rigid.createData()
    qm, vm = 0.5 * (traj.q[1:] + traj.q[:-1]), 0.5 * (traj.qd[1:] + traj.qd[:-1])
    tau = np.array([pin.rnea(rigid, data, a, b, c) for a, b, c in zip(qm, vm, traj.qdd)])
    t_mid = traj.t[:-1] + 0.5 * traj.interval_h
    rest = [k for k in range(traj.N, len(traj.t) - 1, traj.N) if np.all(traj.qd[k] == 0.0)]
    holds = [0, *rest, len(traj.t) - 1]
    samples = sorted([(t_mid[i], 2 * i + 1, tau[i]) for i in range(len(tau))]
                     + [(traj.t[k], 2 * k, pin.computeGeneralizedGravity(rigid, data, traj.q[k])) for k in holds],
                     key=lambda x: (x[0], x[1]))
    t = np.array([x[0] for x in samples])
    u = np.array([x[2] for x in samples])
    return float(np.max(np.abs(np.diff(u, axis=0)) / np.diff(t)[:, None] / robot.torque_rate.limits))


if __name__ == "__main__":
    main()
