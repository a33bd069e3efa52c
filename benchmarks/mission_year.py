"""A year of leo.yaml, one continuous mission per controller (HA, SAC): wall time (target <= 10 min on 2 cores), peak memory.

    python benchmarks/mission_year.py [--lengths 463,5560] [--controllers ha,sac] [--workers 2]

Runs ``python -m mission.run scenarios/leo.yaml --orbits N --controllers ... --workers W`` for
each length (default: a month and a year, ~463 and ~5,560 orbits) in a fresh process and
prints its wall time, simulated days per second, and the peak resident memory of the command
and of its busiest worker (each measured with ``getrusage(RUSAGE_SELF).ru_maxrss`` in that
process; the workers report theirs with each result). Every task is one controller's
continuous mission of the whole length (the sweep's default), so the two controllers run side
by side on the two workers; a worker's memory grows with the orbit it holds (~10 MB per
1,000 orbits), not with a timeline (sweep tasks keep none). ``--chunk-orbits C`` measures the
old cut into independent segments instead. Without the shipped ``sac_leo.safetensors`` it measures ``ha,oracle``
instead, and says so.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
ORBIT_S = 5668.75  # leo.yaml's period [s]


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", default="scenarios/leo.yaml")
    parser.add_argument("--lengths", default="463,5560", help="orbits, comma-separated (5560 ~ one year)")
    parser.add_argument("--controllers", default="ha,sac")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--chunk-orbits", type=float, default=None)
    parser.add_argument("--keep", default=None, help="keep the run folders under this directory")
    args = parser.parse_args()
    controllers = args.controllers
    from mission.controllers.sac import SHIPPED_POLICIES

    if "sac" in controllers.split(",") and not (SHIPPED_POLICIES / "sac_leo.safetensors").is_file():
        controllers = ",".join("oracle" if c == "sac" else c for c in controllers.split(","))
        print(f"note: the shipped sac_leo.safetensors is not there: measuring {controllers} instead of {args.controllers}")
    base = Path(args.keep) if args.keep else Path(tempfile.mkdtemp(prefix="mission_year_"))
    rows = []
    for n in [float(x) for x in args.lengths.split(",")]:
        out = base / f"orbits_{n:g}"
        cmd = [
            sys.executable,
            "-m",
            "mission.run",
            args.scenario,
            "--orbits",
            f"{n:g}",
            "--controllers",
            controllers,
            "--workers",
            str(args.workers),
            "--quiet",
            "--out",
            str(out),
        ]
        if args.chunk_orbits:
            cmd += ["--chunk-orbits", f"{args.chunk_orbits:g}"]
        load0 = os.getloadavg()[0]
        t0 = time.perf_counter()
        proc = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True)
        wall = time.perf_counter() - t0
        if proc.returncode != 0:
            print(proc.stderr[-2000:])
            return proc.returncode
        stats = json.loads((out / "run_stats.json").read_text())
        days = n * ORBIT_S / 86400
        rows.append((n, days, wall, stats))
        print(
            f"{n:7g} orbits ({days:6.1f} days) x {controllers}: {wall:6.1f} s wall, "
            f"{days * len(controllers.split(',')) / wall:5.2f} sim-days/s in all; tasks {stats['tasks']}; "
            f"peak RSS: command {stats['parent_peak_rss_MB']:.0f} MB ({stats['parent_peak_rss_before_tables_MB']:.0f} MB before the "
            f"final tables), busiest worker {stats['worker_peak_rss_MB']:.0f} MB; "
            f"load {load0:.2f} -> {os.getloadavg()[0]:.2f}",
            flush=True,
        )
    if len(rows) >= 2:
        (n0, _, w0, s0), (n1, _, w1, s1) = rows[0], rows[-1]
        print(
            f"memory {n0:g} -> {n1:g} orbits: command {s0['parent_peak_rss_MB']:.0f} -> {s1['parent_peak_rss_MB']:.0f} MB, "
            f"worker {s0['worker_peak_rss_MB']:.0f} -> {s1['worker_peak_rss_MB']:.0f} MB; wall x{w1 / w0:.1f} for "
            f"x{n1 / n0:.1f} the orbits"
        )
    if not args.keep:
        import shutil

        shutil.rmtree(base, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
