"""What the secure key costs a mission run: its share of the wall time of ``mission run``.

    python benchmarks/key_cost.py [--scenario scenarios/leo.yaml] [--orbits 15] [--controllers ha,model]

Runs the whole job (every controller, tables, figures, report) as ``mission run`` does and
times it; then times, on a fresh copy of the same orbit (cold caches, as in the run), every
piece the key adds: :func:`mission.reporting.key.mission_key` in each controller's summary, the
pass table's key columns and the key figure. Prints both and the ratio key / (run - key); the
issue's budget is 10 %.
"""

import argparse
import dataclasses
import sys
import tempfile
import time
from pathlib import Path

import pandas as pd

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from mission.engine.job import mission_job  # noqa: E402
from mission.reporting.key import key_table, mission_key, mission_passes, plot_key, rates_of  # noqa: E402
from mission.scenario import load_scenario  # noqa: E402


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenario", default=str(ROOT / "scenarios" / "leo.yaml"))
    ap.add_argument("--orbits", type=float, default=15.0)
    ap.add_argument("--controllers", default="ha,model")
    a = ap.parse_args()
    sc = load_scenario(a.scenario)
    names = a.controllers.split(",")
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        run = mission_job(sc, names, sc.seed, a.orbits, Path(tmp) / "run")
        total = time.perf_counter() - t0
        orbit = dataclasses.replace(run.orbit)  # a new object: the key's caches start cold
        duration = max(r.duration_s for r in run.results)
        t1 = time.perf_counter()
        for r in run.results:
            mission_key(sc, orbit, r.controller, r.pass_rates, duration)  # (the summary's fields, the table)
        t2 = time.perf_counter()
        passes = mission_passes(sc, orbit, duration)  # the pass table's own rows (not the key's: it exists anyway)
        t2b = time.perf_counter()
        table = pd.concat([passes, key_table(sc, orbit, passes, rates_of(run.results))], axis=1)
        t2c = time.perf_counter()
        plot_key(sc, orbit, table, names, Path(tmp) / "key.png")
        t3 = time.perf_counter()
    key = (t2 - t1) + (t3 - t2b)
    print(f"{sc.name}, {a.orbits:g} orbits x {len(names)} controllers ({', '.join(names)}):")
    print(f"  mission run (job: runs, tables, figures, report)  {total:7.2f} s")
    print(f"  of which the key: summaries {t2 - t1:.3f} s + pass table's key columns {t2c - t2b:.3f} s + figure {t3 - t2c:.3f} s = {key:.3f} s")
    print(f"  key / (run without the key) = {key / (total - key):.3f}  (budget 0.10)")


if __name__ == "__main__":
    main()
