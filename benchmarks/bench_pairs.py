"""Benchmark: the weld-pair sweep of sequence.order optimise (issue 13), its wall time and per-pair cost.

Copies the project's files (git ls-files) into a fresh folder, runs Snakemake there for one station's
order target only (every pair job and the order, nothing of steps ii-iii on the order), and prints
the sweep's wall time and, from the order job's pairs table, what one pair costs: the pair's own
work (planning with simplification, velocity tuning, the whole job body) and the job's overhead
(wall time per job on the cores minus its work).

    python benchmarks/bench_pairs.py                                  # stud_welding, 2 cores
    python benchmarks/bench_pairs.py --station tiny_sequence --config config/sequence_test/config.yaml \
        --scenario base
    python benchmarks/bench_pairs.py --keep /tmp/seq                  # keep the folder (continue the run there)
"""

from __future__ import annotations

import argparse
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def copy_tree(dst: Path) -> None:
    files = subprocess.run(["git", "ls-files", "--cached", "--others", "--exclude-standard"], cwd=ROOT,
                           capture_output=True, text=True, check=True).stdout.split()
    for f in files:
        src = ROOT / f
        if src.is_file():
            (dst / f).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(src, dst / f)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--station", default="stud_welding")
    ap.add_argument("--scenario", default="sequenced")
    ap.add_argument("--config", default="config/sequence/config.yaml")
    ap.add_argument("--cores", type=int, default=2)
    ap.add_argument("--keep", type=Path, default=None, help="run in this folder and keep it")
    a = ap.parse_args()
    import pandas as pd

    work = a.keep or Path(tempfile.mkdtemp(prefix="bench_pairs_"))
    work.mkdir(parents=True, exist_ok=True)
    copy_tree(work)
    target = f"results/{a.station}/{a.scenario}/sequence/order.json"
    cmd = [sys.executable, "-m", "snakemake", "--cores", str(a.cores), "--configfile", a.config, "--", target]
    t0 = time.monotonic()
    r = subprocess.run(cmd, cwd=work, capture_output=True, text=True)
    wall = time.monotonic() - t0
    if r.returncode != 0:
        sys.exit(f"snakemake failed ({r.returncode}):\n{r.stderr[-3000:]}")
    pairs = pd.read_parquet(work / f"results/{a.station}/{a.scenario}/sequence/pairs.parquet")
    orders = pd.read_parquet(work / f"results/{a.station}/{a.scenario}/sequence/orders.parquet").set_index("order")
    n = len(pairs)
    print(f"{a.station}/{a.scenario}: {n} pair jobs and the order on {a.cores} cores: {wall:.0f} s wall "
          f"({wall / 60:.1f} min), {a.cores * wall / n:.2f} core-s per pair")
    print(f"  pairs ok: {(pairs.status == 'ok').sum()} of {n}; straight: {int(pairs.straight.sum())}")
    for col, what in (("planning_time_s", "planning + simplification"), ("tuning_time_s", "velocity tuning"),
                      ("job_time_s", "plan, tune and verify in the job")):
        s = pairs[col]
        print(f"  {what:<28} median {s.median():.2f} s, mean {s.mean():.2f} s, max {s.max():.2f} s, "
              f"sum {s.sum():.0f} s")
    print(f"  job overhead (core-s per pair minus its work): {a.cores * wall / n - pairs.job_time_s.mean():.2f} s")
    for label in ("given", "optimised"):
        o = orders.loc[label]
        print(f"  {label:<9} cost {o.cost_s:.3f} s, travel {o.travel_time_s:.3f} s, {o.status} {o.solver} "
              f"({o.solve_time_s:.1f} s)")
    print(f"  folder: {work}{'' if a.keep else ' (temporary)'}")
    if not a.keep:
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main()
