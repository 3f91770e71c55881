"""The track_trajectory job of one station and weight run by hand on another perturbation set.

    python benchmarks/track_set.py --station stud_welding --ce 1e-8 --set montecarlo --samples 20 --seed 0 \
        [--scenario base] [--segments 3 18] [--out tracking_mc]

Runs ``workflow/scripts/track_trajectory.py`` exactly as its rule does (the params of
``ecomotion.jobs.params.track_params``), with ``settings.tracking.perturbations`` (and samples, seed)
replaced, on the segments whose optimised motion exists (all, or those given), and writes its two
tables under ``results/<station>/<scenario>/<out>/ce<c_e>/`` instead of ``tracking/``: a check of
the default set against a larger one on the same motions (``benchmarks/tracking_table.py ... --tracking-dir
<out>`` prints them). Run in the project directory, after step (iii).
"""

from __future__ import annotations

import argparse
import runpy
import sys
from pathlib import Path
from types import SimpleNamespace

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "workflow"))

from ecomotion.jobs import params as job_params  # noqa: E402
from ecomotion.jobs.config import read_config  # noqa: E402
from ecomotion.jobs.layout import CACHE_DIR, PATHS, ce_label, station_robot  # noqa: E402
from ecomotion.station.prepared import prepared_station  # noqa: E402
from ecomotion.station.schema import station_path  # noqa: E402
from ecomotion.tracking.perturb import SETS  # noqa: E402


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--config", default="config/config.yaml")
    ap.add_argument("--station", required=True)
    ap.add_argument("--scenario", default="base")
    ap.add_argument("--ce", type=float, required=True)
    ap.add_argument("--set", choices=SETS, default="montecarlo")
    ap.add_argument("--samples", type=int, default=20)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--segments", type=int, nargs="*", default=None, help="segment indices (default: all there)")
    ap.add_argument("--out", default="tracking_set", help="folder under results/<station>/<scenario>/")
    a = ap.parse_args(argv)
    if a.out == "tracking":
        ap.error("--out tracking would overwrite the workflow's own tables")
    cfg = read_config(a.config)
    p = prepared_station(station_path(cfg["stations_dir"], a.station), cfg["scenarios"][a.scenario], CACHE_DIR,
                         robot=station_robot(a.station))
    prm = job_params.track_params(p, a.ce)
    prm["tracking"] = prm["tracking"] | {"perturbations": a.set, "samples": a.samples, "seed": a.seed}
    wc = {"station": a.station, "scenario": a.scenario, "ce": ce_label(a.ce)}
    files = [PATHS["solve_ocp"]["trajectory"].format(segment=f"seg{s:02d}", **wc) for s in prm["segments"]]
    have = [(s, f) for s, f in zip(prm["segments"], files)
            if Path(f).exists() and (a.segments is None or s in a.segments)]
    if not have:
        ap.error(f"no optimised motion of {a.station}/{a.scenario} at c_e {a.ce:g} (run step (iii) first)")
    prm["segments"] = [s for s, _ in have]
    out = {k: v.format(**wc).replace("/tracking/", f"/{a.out}/").replace("/logs/track_", f"/logs/{a.out}_")
           for k, v in PATHS["track_trajectory"].items()}
    job = runpy.run_path(str(ROOT / "workflow" / "scripts" / "track_trajectory.py"))
    job["main"](SimpleNamespace(optimized=[f for _, f in have]), SimpleNamespace(**out), SimpleNamespace(track=prm),
                out["log"])
    print(f"{len(have)} segments -> {out['table']} (log {out['log']})")


if __name__ == "__main__":
    main()
