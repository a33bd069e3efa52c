"""Fingerprints of every shipped mission: one SHA-256 per (scenario, controller) of its records.

A refactor of the engine must leave every mission the same to the bit. This script runs each
shipped scenario (``scenarios/*.yaml``) for ``--orbits`` orbits with every controller, hashes the
summary, the recalibrations, the timeline and the vibrations (their ``repr``: floats to the last
bit), and prints one line per run. ``--save FILE`` writes the table, ``--check FILE`` compares
against a saved one and exits non-zero on any difference.

    python benchmarks/engine_fingerprint.py --save /tmp/before.json     # on the old code
    python benchmarks/engine_fingerprint.py --check /tmp/before.json    # on the new code
"""

from __future__ import annotations

import argparse
import hashlib
import json
import sys
import time
from pathlib import Path

from mission.controllers.config import CONTROLLER_NAMES
from mission.engine import orbit_for, run_mission
from mission.scenario import load_scenario


def fingerprint(result) -> str:
    """SHA-256 of everything a run recorded (``repr`` keeps every float's last bit)."""
    h = hashlib.sha256()
    for part in (result.summary, result.recalibrations, result.timeline, result.vibrations):
        h.update(repr(part).encode())
    return h.hexdigest()


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--orbits", type=float, default=45.0)
    p.add_argument("--scenarios", default=None, help="comma-separated names (default: every scenarios/*.yaml)")
    p.add_argument("--controllers", default=",".join(CONTROLLER_NAMES))
    p.add_argument("--save", type=Path)
    p.add_argument("--check", type=Path)
    a = p.parse_args(argv)
    names = a.scenarios.split(",") if a.scenarios else sorted(q.stem for q in Path("scenarios").glob("*.yaml"))
    table: dict[str, str] = {}
    t0 = time.perf_counter()
    for name in names:
        sc = load_scenario(f"scenarios/{name}.yaml")
        orbit = orbit_for(sc, a.orbits)
        for ctl in a.controllers.split(","):
            table[f"{name}/{ctl}"] = fp = fingerprint(run_mission(sc, ctl, orbits=a.orbits, orbit=orbit))
            print(f"{name:16s} {ctl:12s} {fp[:16]}", flush=True)
    print(f"{len(table)} runs in {time.perf_counter() - t0:.0f} s")
    if a.save:
        a.save.write_text(json.dumps(table, indent=1, sort_keys=True))
    if a.check:
        old = json.loads(a.check.read_text())
        diff = sorted(k for k in table if old.get(k) != table[k])
        print("identical to the bit" if not diff else "DIFFERENT: " + ", ".join(diff))
        return 1 if diff else 0
    return 0


if __name__ == "__main__":
    sys.exit(main())
