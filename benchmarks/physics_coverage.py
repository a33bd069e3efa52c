"""Which pinned physics functions a mission flies: a coverage run of one leo mission.

The unit tests pin physics functions (they import them from ``mission.source``, ``orbit``,
``thermal``, ``power``, ``disturbances``). This script runs one mission (``mission run``, every
controller given, in this process with the disk cache off, under ``coverage``) and prints, for each function a test
imports, whether the mission executed it, and which other job calls it when it did not (the
``source`` command, the benchmark, scenario validation, the reference integrator). A function
that only tests call is dead weight: use it or remove it (issue 19).

    python benchmarks/physics_coverage.py [--scenario scenarios/leo.yaml] [--orbits 15]

Needs ``coverage`` (``pip install coverage``).
"""

from __future__ import annotations

import argparse
import ast
import importlib
import inspect
import sys
import tempfile
from pathlib import Path

PHYSICS = ("mission.source", "mission.orbit", "mission.thermal", "mission.power", "mission.disturbances")
ROOT = Path(__file__).resolve().parents[1]


def pinned_functions() -> dict[str, set[str]]:
    """``{module: {function names}}`` that some test imports from a physics module."""
    out: dict[str, set[str]] = {}
    for path in (ROOT / "tests").rglob("test_*.py"):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom) and node.module and node.module.startswith(PHYSICS):
                for alias in node.names:
                    out.setdefault(node.module, set()).add(alias.name)
    return out


def callers(qualname: str, sources: dict[Path, str]) -> list[str]:
    """The other jobs that call a function the mission did not fly: the files (package or benchmarks) that call
    ``name(`` other than where it is defined, at most three."""
    import re

    name = qualname.rsplit(".", 1)[-1]
    call = re.compile(rf"(?<![\w]){re.escape(name)}\(")
    found = [
        str(p.relative_to(ROOT)) for p, text in sorted(sources.items()) if any(call.search(line) and f"def {name}(" not in line for line in text.splitlines())
    ]
    return found[:3] + ([f"+{len(found) - 3} more"] if len(found) > 3 else [])


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenario", default=str(ROOT / "scenarios" / "leo.yaml"))
    ap.add_argument("--orbits", default="15")
    ap.add_argument("--controllers", default="ha,oracle,model,sac_mission")
    a = ap.parse_args(argv)
    import os

    import coverage

    # Everything in this process (coverage does not follow the forked workers) and computed, not read
    # from the disk cache (mission/cache.py): what a mission executes, not what an earlier run stored.
    os.environ["MISSION_WORKERS"] = "1"
    os.environ["MISSION_CACHE_DIR"] = "off"
    cov = coverage.Coverage(source=list(PHYSICS))
    with tempfile.TemporaryDirectory() as tmp:
        cov.start()
        from mission.cli.main import main as mission_main

        rc = mission_main(["run", a.scenario, "--controllers", a.controllers, "--orbits", a.orbits, "--out", str(Path(tmp) / "run"), "--quiet"])
        cov.stop()
    if rc not in (0, None):
        print(f"the mission failed (exit {rc})")
        return 1
    data = cov.get_data()
    rows = []
    for module, names in sorted(pinned_functions().items()):
        mod = importlib.import_module(module)
        for name in sorted(names):
            obj = getattr(mod, name, None)
            targets = []
            if inspect.isfunction(obj):
                targets = [obj]
            elif inspect.isclass(obj):
                targets = [m for _, m in inspect.getmembers(obj, inspect.isfunction) if m.__module__ == obj.__module__]
            for fn in targets:
                try:
                    src = inspect.getsourcefile(fn)
                    lines, start = inspect.getsourcelines(fn)
                except (OSError, TypeError):  # made by dataclasses: no source of its own
                    continue
                executed = set(data.lines(src) or ())
                body = range(start + 1, start + len(lines))
                rows.append((f"{fn.__module__}.{fn.__qualname__}", any(n in executed for n in body)))
    rows = sorted(set(rows))
    flown = sum(ok for _, ok in rows)
    width = max(len(r[0]) for r in rows)
    sources = {p: p.read_text() for p in [*(ROOT / "mission").rglob("*.py"), *(ROOT / "benchmarks").glob("*.py")]}
    for name, ok in rows:
        others = "" if ok else ", ".join(callers(name, sources)) or "no caller outside the tests (a reference they check against)"
        print(f"{name:{width}s}  {'flown' if ok else '-'}  {others}".rstrip())
    print(f"\n{flown} of {len(rows)} pinned physics functions and methods ran in the mission")
    return 0


if __name__ == "__main__":
    sys.exit(main())
