"""Speed-up of a sweep with 2 local workers over 1 (target >= 1.7x on a 2-core machine).

    python benchmarks/sweep_speedup.py [--scenario scenarios/leo.yaml] [--orbits 300] [--seeds 4] [--repeats 2]

Runs the same sweep (controllers x seeds x independent segments of 15 orbits, a task each;
160 tasks of ~0.25 s by default) on a local process pool of 1 and of 2 workers, alternately ``--repeats`` times, keeps
the fastest wall time of each, checks that both give byte-identical tables, and prints the
speed-up of the whole command and of its parallel part (the tasks, without the pool's start and
the final tables and report), with the machine's load average (other processes on the same
cores make it noisy: read it with the load).
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from mission.scenario import load_scenario  # noqa: E402
from mission.sweep import run_sweep  # noqa: E402

TABLES = ("tasks.csv", "summary.csv", "comparison.csv", "recalibrations.csv")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", default="scenarios/leo.yaml")
    parser.add_argument("--controllers", default="ha,oracle")
    parser.add_argument("--orbits", type=float, default=300.0)
    parser.add_argument("--chunk-orbits", type=float, default=15.0)
    parser.add_argument("--seeds", type=int, default=4)
    parser.add_argument("--repeats", type=int, default=2)
    args = parser.parse_args()
    scenario = load_scenario(args.scenario)
    names = args.controllers.split(",")
    walls: dict[int, list[float]] = {1: [], 2: []}
    phases: dict[int, list[float]] = {1: [], 2: []}
    loads = [os.getloadavg()[0]]
    with tempfile.TemporaryDirectory() as tmp:
        outs = {}
        for r in range(args.repeats):
            for workers in (1, 2):
                out = Path(tmp) / f"w{workers}-r{r}"
                t0 = time.perf_counter()
                info = run_sweep(scenario, names, args.seeds, args.orbits, args.chunk_orbits, scenario.seed, out, workers=workers, quiet=True)
                walls[workers].append(time.perf_counter() - t0)
                phases[workers].append(info["tasks_phase_s"])
                loads.append(os.getloadavg()[0])
                outs[workers] = out
                print(
                    f"  {workers} worker(s), repeat {r}: {walls[workers][-1]:.1f} s ({info['tasks']} tasks, "
                    f"tasks phase {info['tasks_phase_s']:.1f} s, {info['task_cpu_s']:.1f} s CPU inside tasks, "
                    f"final tables and report {info['finalize_s']:.1f} s)",
                    flush=True,
                )
        same = all((outs[1] / t).read_bytes() == (outs[2] / t).read_bytes() for t in TABLES)
    best1, best2 = min(walls[1]), min(walls[2])
    print(
        f"sweep: {args.scenario}, {args.controllers}, {args.seeds} seeds x {args.orbits:g} orbits in segments of "
        f"{args.chunk_orbits:g} = {info['tasks']} tasks; cpu_count={os.cpu_count()}"
    )
    print(
        f"1 worker: {best1:.1f} s, 2 workers: {best2:.1f} s (best of {args.repeats}); speed-up {best1 / best2:.2f}x (target >= 1.7x); tables identical: {same}"
    )
    p1, p2 = min(phases[1]), min(phases[2])
    print(f"parallel part (the tasks): {p1:.1f} s -> {p2:.1f} s, speed-up {p1 / p2:.2f}x")
    print(f"load average (1 min) during the runs: {min(loads):.2f} .. {max(loads):.2f}")
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main())
