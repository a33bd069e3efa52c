"""Engine speed: seconds per simulated day, accuracy against the 30-s reference, sweeps, a year.

    python benchmarks/engine_speed.py [--scenarios leo,iss_like,...] [--controllers oracle,ha,sac,sac_mission,model]
                                      [--sweep-tasks 16,4] [--year] [--skip-sweep] [--baseline DIR]
    python benchmarks/engine_speed.py --compare DIR [--head DIR2] [--rounds 3] [--scenarios leo] [--controllers ...]

Prints, in one run (issue 14):

1. **Seconds per simulated day**, one process, after a warm-up, for each scenario and controller,
   with the batch stepping (the engine) and the per-step reference (one SimPy event per 30-s
   step, ``stepping="reference"``: the engine as it was) measured back to back, and their ratio.
   Targets: oracle <= 0.1 s, HA and SAC <= 0.2 s, model <= 0.5 s on leo.
2. **Accuracy**: the largest temperature and uptime differences between the two steppings
   (the issue allows 0.05 K and 0.002), and for the thermal network alone the 30-s Euler and
   the long-interval integrator (:mod:`mission.thermal.reference`) against scipy's LSODA on a
   day of each scenario's loads.
3. **Sweep speed-up** of 2 workers over 1 on N-task sweeps (``--sweep-tasks``: N/2 seeds x the
   two ``--sweep-controllers``; each task ``--sweep-orbits`` long), tables checked identical,
   beside this machine's own ceiling: the 2-process speed-up of a pure-Python loop, measured
   in the same run (on a shared 2-core VM it is well under 2).
4. With ``--year``: a continuous simulated year of leo (5,560 orbits) per controller, the
   controllers spread over 2 processes (the orbit propagated once, before the pool forks),
   wall time and each process's peak memory.

``--compare DIR`` prints only HEAD / DIR per scenario and controller, from fresh processes of each
checkout interleaved round by round (issue 22's engine-speed ratio against an older commit).

Timings on a shared machine are noisy: read the ratios measured in the same run.
"""

from __future__ import annotations

import argparse
import math
import multiprocessing
import os
import resource
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from mission.engine import orbit_for, run_mission  # noqa: E402
from mission.scenario import load_scenario  # noqa: E402

TEMPS = ("structure_C", "bench_C", "oven_C")


def _day(scenario, name, orbit, orbits, stepping):
    # CPU time of this process: on a shared machine it is what one core spends (wall adds the waits).
    t0 = time.process_time()
    res = run_mission(scenario, name, orbits=orbits, orbit=orbit, stepping=stepping)
    return time.process_time() - t0, res


def per_day(scenarios, controllers, orbits):
    print(f"1-2. CPU seconds per simulated day ({orbits:g} orbits, one process) and batch-vs-reference differences")
    print(f"{'scenario':16s} {'controller':10s} {'reference s/day':>15s} {'batch s/day':>12s} {'speed-up':>8s} {'max dT [K]':>11s} {'d uptime':>9s}")
    worst = {}
    for name in scenarios:
        sc = load_scenario(ROOT / "scenarios" / f"{name}.yaml")
        orbit = orbit_for(sc, orbits)
        days = orbits * orbit.period_s / 86400
        run_mission(sc, "oracle", orbits=1, orbit=orbit)  # warm-up: tables, caches, imports
        for c in controllers:
            w_ref, ref = _day(sc, c, orbit, orbits, "reference")
            w_new, new = _day(sc, c, orbit, orbits, "batch")
            d_t = max(max(abs(a[k] - b[k]) for a, b in zip(ref.timeline, new.timeline)) for k in TEMPS)
            d_up = abs(ref.summary["uptime"] - new.summary["uptime"])
            worst[c] = max(worst.get(c, 0.0), w_new / days)
            print(f"{name:16s} {c:10s} {w_ref / days:15.3f} {w_new / days:12.3f} {w_ref / w_new:7.1f}x {d_t:11.2e} {d_up:9.2e}", flush=True)
    print(
        "   worst batch s/day: "
        + ", ".join(f"{c} {v:.3f}" for c, v in worst.items())
        + " (targets: oracle 0.1, ha 0.2, sac 0.2, model 0.5; sac_mission, the default leo's learned controller, has none)"
    )


_BASELINE_SNIPPET = """
import sys, time
from mission.engine import orbit_for, run_mission
from mission.scenario import load_scenario
orbits = float(sys.argv[3])
for name in sys.argv[1].split(","):
    sc = load_scenario(f"scenarios/{name}.yaml"); orbit = orbit_for(sc, orbits)
    run_mission(sc, "oracle", orbits=1, orbit=orbit)
    for c in sys.argv[2].split(","):
        t0 = time.process_time(); run_mission(sc, c, orbits=orbits, orbit=orbit); w = time.process_time() - t0
        print(name, c, w / (orbits * orbit.period_s / 86400), flush=True)
"""


def baseline(path, scenarios, controllers, orbits):
    """CPU s/day of another checkout of the project (e.g. ``git archive <commit> | tar -x -C DIR``)."""
    import subprocess

    print(f"\n1b. baseline: the checkout at {path} (its own engine), CPU s/day, same scenarios")
    proc = subprocess.run(
        [sys.executable, "-c", _BASELINE_SNIPPET, ",".join(scenarios), ",".join(controllers), str(orbits)],
        cwd=path,
        env={**os.environ, "PYTHONPATH": str(path)},
        capture_output=True,
        text=True,
    )
    if proc.returncode != 0:
        print(proc.stderr[-2000:])
        return
    for line in proc.stdout.splitlines():
        name, c, v = line.split()
        print(f"   {name:16s} {c:10s} {float(v):8.3f}")


def compare(path, scenarios, controllers, orbits, rounds, head=ROOT):
    """HEAD against another checkout, interleaved: ``rounds`` times, a fresh process of each in turn, CPU s/day.

    Each process runs :data:`_BASELINE_SNIPPET` (its own checkout's engine and scenarios, after a
    warm-up); the fastest of the rounds counts for each side, and the ratio HEAD / baseline per
    (scenario, controller) is what to read on a shared machine (both sides saw the same load).
    """
    import statistics
    import subprocess

    print(f"\n1c. HEAD / {path}: CPU s/day, fastest of {rounds} interleaved rounds of one fresh process each ({orbits:g} orbits)")
    best: dict[tuple[str, str, str], float] = {}
    paired: dict[tuple[str, str], list[float]] = {}
    for r in range(rounds):
        now: dict[tuple[str, str, str], float] = {}
        for label, root in (("HEAD", head), ("baseline", path))[:: 1 if r % 2 == 0 else -1]:  # who goes first alternates
            proc = subprocess.run(
                [sys.executable, "-c", _BASELINE_SNIPPET, ",".join(scenarios), ",".join(controllers), str(orbits)],
                cwd=root,
                env={**os.environ, "PYTHONPATH": str(root)},
                capture_output=True,
                text=True,
            )
            if proc.returncode != 0:
                print(proc.stderr[-2000:])
                return
            for line in proc.stdout.splitlines():
                name, c, v = line.split()
                key = (label, name, c)
                now[key] = float(v)
                best[key] = min(best.get(key, float("inf")), float(v))
        for name in scenarios:
            for c in controllers:
                paired.setdefault((name, c), []).append(now[("HEAD", name, c)] / now[("baseline", name, c)])
    # The host's speed can change from minute to minute: the median of each round's own ratio (two adjacent
    # runs) is steadier than the ratio of the fastest runs, which may come from different minutes.
    print(f"   {'scenario':16s} {'controller':12s} {'HEAD':>8s} {'baseline':>9s} {'ratio':>6s} {'paired':>7s}")
    for name in scenarios:
        for c in controllers:
            h, b = best[("HEAD", name, c)], best[("baseline", name, c)]
            print(f"   {name:16s} {c:12s} {h:8.4f} {b:9.4f} {h / b:6.2f} {statistics.median(paired[(name, c)]):7.2f}")


def thermal_accuracy(scenarios):
    from scipy.integrate import solve_ivp

    from mission.constants import ZERO_CELSIUS_K as K0
    from mission.thermal.loads import sun_tracking_terms_W
    from mission.thermal.network import ThermalNetwork
    from mission.thermal.reference import IntegrationStats, integrate, network_rhs

    print(
        "\n2b. thermal network alone, one day of each scenario's loads (orbit samples held over their 30-s step), "
        "max |T - T_LSODA| over the nodes (structure, bench, oven) [K]"
    )
    for name in scenarios:
        sc = load_scenario(ROOT / "scenarios" / f"{name}.yaml")
        orbit = orbit_for(sc, 15)
        cfg, dt, sun = sc.thermal, sc.mission.step_s, orbit.sunlit_fraction
        n = len(sun) - 1
        per_sun, always = sun_tracking_terms_W(cfg)
        always += cfg.structure.dissipation_W
        net = ThermalNetwork(cfg)
        y0 = [net.state.structure_C + K0, net.state.bench_C + K0, net.state.oven_C + K0, net.heater.integral_W]
        t0 = time.perf_counter()
        ref = [[net.state.structure_C, net.state.bench_C, net.state.oven_C]]
        for k in range(n):
            s = net.step(dt, float(sun[k]))
            ref.append([s.structure_C, s.bench_C, s.oven_C])
        w_euler = time.perf_counter() - t0
        ref = np.array(ref)
        rhs, jac = network_rhs(
            cfg, lambda t: per_sun * float(sun[min(int(math.floor(t / dt)), n)]) + always, lambda t: cfg.bench.dissipation_W, lambda t: cfg.oven.max_power_W
        )
        breaks = (np.nonzero(np.diff(sun[:n]) != 0)[0] + 1) * dt
        grid = np.arange(n + 1) * dt
        stats = IntegrationStats()
        t0 = time.perf_counter()
        fast = integrate(rhs, jac, 0.0, y0, grid, breaks, rtol=1e-6, atol=1e-4, stats=stats)[:, :3] - K0
        w_fast = time.perf_counter() - t0
        edges = [0.0, *breaks.tolist(), grid[-1]]
        y, lsoda = np.array(y0), [np.array(y0)]
        t0 = time.perf_counter()
        for a, b in zip(edges[:-1], edges[1:]):
            mid = 0.5 * (a + b)
            sol = solve_ivp(lambda t, yy: rhs(mid, yy), (a, b), y, method="LSODA", rtol=1e-10, atol=1e-8, t_eval=grid[(grid > a) & (grid <= b)])
            lsoda.extend(sol.y.T)
            y = sol.y[:, -1]
        w_lsoda = time.perf_counter() - t0
        lsoda = np.array(lsoda)[:, :3] - K0
        settled = grid > 600
        e_euler = np.abs(ref - lsoda).max(axis=0)
        e_euler_settled = np.abs(ref[settled] - lsoda[settled]).max(axis=0)
        e_fast = np.abs(fast - lsoda).max(axis=0)
        print(
            f"   {name:16s} 30-s Euler {np.round(e_euler, 4)} (after 10 min {np.round(e_euler_settled, 4)}), "
            f"integrator {np.round(e_fast, 4)} in {stats.steps} steps ({stats.rejected} rejected); "
            f"wall: Euler {w_euler * 1e3:.0f} ms, integrator {w_fast * 1e3:.0f} ms, LSODA {w_lsoda * 1e3:.0f} ms"
        )


def _spin(n):
    s = 0
    for i in range(n):
        s += i * i % 7
    return s


def machine_ceiling(repeats=3, n=4_000_000):
    """The 2-process speed-up of a pure-Python loop: what this machine gives trivially parallel work."""
    ctx = multiprocessing.get_context("fork")
    ratios = []
    with ctx.Pool(2) as pool:
        pool.map(_spin, [1000, 1000])
        for _ in range(repeats):
            t0 = time.perf_counter()
            _spin(n)
            _spin(n)
            one = time.perf_counter() - t0
            t0 = time.perf_counter()
            pool.map(_spin, [n, n])
            ratios.append(one / (time.perf_counter() - t0))
    return float(np.median(ratios)), ratios


def sweep_speedup(task_counts, controllers, scenario_name, orbit_counts=(15.0,), repeats=3):
    from mission.sweep import run_sweep

    ceiling, ratios = machine_ceiling()
    print(
        f"\n3. sweep speed-up, 2 workers over 1 ({scenario_name}, controllers {','.join(controllers)}; cpu_count={os.cpu_count()}, "
        f"load {os.getloadavg()[0]:.2f})\n   this machine's own ceiling: a pure-Python loop in 2 processes runs "
        f"{ceiling:.2f}x (median of {', '.join(f'{r:.2f}' for r in ratios)})"
    )
    sc = load_scenario(ROOT / "scenarios" / f"{scenario_name}.yaml")
    with tempfile.TemporaryDirectory() as tmp:  # warm this process (its first report imports matplotlib, pyarrow)
        run_sweep(sc, controllers, 1, 1.0, 1.0, sc.seed, Path(tmp) / "warm", workers=1, quiet=True)
    for orbits in orbit_counts:
        for n in task_counts:
            seeds = max(1, n // len(controllers))
            ratios, phase_ratios, walls, cpus, same = [], [], {1: [], 2: []}, {1: [], 2: []}, True
            for _ in range(repeats):  # alternate, so that the machine's other load falls on both
                with tempfile.TemporaryDirectory() as tmp:
                    w, ph, outs = {}, {}, {}
                    for workers in (1, 2):
                        out = Path(tmp) / f"w{workers}"
                        t0 = time.perf_counter()
                        info = run_sweep(sc, controllers, seeds, orbits, orbits, sc.seed, out, workers=workers, quiet=True)
                        w[workers], ph[workers], outs[workers] = time.perf_counter() - t0, info["tasks_phase_s"], out
                        walls[workers].append(w[workers])
                        cpus[workers].append(info["task_cpu_s"] / info["ran"])
                    same = same and all(
                        (outs[1] / t).read_bytes() == (outs[2] / t).read_bytes() for t in ("tasks.csv", "summary.csv", "comparison.csv", "recalibrations.csv")
                    )
                ratios.append(w[1] / w[2])
                phase_ratios.append(ph[1] / ph[2])
            print(
                f"   {seeds * len(controllers):3d} tasks of {orbits:g} orbits: 1 worker {np.median(walls[1]):.1f} s, 2 workers "
                f"{np.median(walls[2]):.1f} s: {np.median(ratios):.2f}x (median of {', '.join(f'{r:.2f}' for r in ratios)}; "
                f"tasks phase {np.median(phase_ratios):.2f}x; CPU per task {np.median(cpus[1]):.2f} -> {np.median(cpus[2]):.2f} s "
                f"with two at once); tables identical: {same}",
                flush=True,
            )


_YEAR: dict = {}


def _year_one(name):
    sc, orbit, orbits = _YEAR["scenario"], _YEAR["orbit"], _YEAR["orbits"]
    t0, c0 = time.perf_counter(), time.process_time()
    res = run_mission(sc, name, orbits=orbits, orbit=orbit, timeline=False)  # as a sweep task: no timeline kept
    return (
        name,
        time.perf_counter() - t0,
        time.process_time() - c0,
        resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
        res.summary["uptime"],
        res.summary["recalibrations"],
    )


def year(controllers, orbits):
    print(f"\n4. a continuous simulated year: leo, {orbits:g} orbits per controller, one mission each, 2 processes")
    sc = load_scenario(ROOT / "scenarios" / "leo.yaml")
    t0, c0 = time.perf_counter(), time.process_time()
    _YEAR.update(scenario=sc, orbit=orbit_for(sc, orbits), orbits=orbits)
    t_orbit = time.perf_counter() - t0
    print(f"   orbit propagated once: {t_orbit:.1f} s wall, {time.process_time() - c0:.1f} s CPU", flush=True)
    t1 = time.perf_counter()
    ctx = multiprocessing.get_context("fork")
    # Longest first, so that two processes finish together.
    order = sorted(controllers, key=lambda c: {"model": 0, "sac": 1, "ha": 2, "spsa": 3}.get(c, 9))
    with ctx.Pool(2) as pool:
        days = orbits * _YEAR["orbit"].period_s / 86400
        for name, wall, cpu, rss, up, recal in pool.imap_unordered(_year_one, order):
            print(
                f"   {name:7s} {wall:6.1f} s wall, {cpu:6.1f} s CPU ({cpu / days:.3f} CPU s/day), "
                f"peak RSS {rss:.0f} MB, uptime {up:.4f}, {recal} recalibrations",
                flush=True,
            )
    t_pool = time.perf_counter() - t1
    print(
        f"   year x {len(controllers)} controllers: {t_orbit + t_pool:.1f} s wall in all "
        f"({t_orbit:.1f} s orbit + {t_pool:.1f} s missions on 2 processes; target <= 120 s)"
    )


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenarios", default="leo,iss_like,dawn_dusk,power_starved,vibration_heavy")
    ap.add_argument("--controllers", default="oracle,ha,sac,sac_mission,model")
    ap.add_argument("--orbits", type=float, default=15.0)
    ap.add_argument("--sweep-tasks", default="16,4", help="tasks per sweep (seeds x sweep controllers)")
    ap.add_argument("--sweep-orbits", default="15,150", help="orbits per task")
    ap.add_argument("--sweep-repeats", type=int, default=3, help="1-worker/2-worker pairs per sweep (the median is printed)")
    ap.add_argument("--sweep-controllers", default="ha,oracle")
    ap.add_argument("--skip-sweep", action="store_true")
    ap.add_argument("--baseline", default=None, help="a checkout of an earlier version to time in the same run")
    ap.add_argument("--compare", default=None, help="a checkout to compare with, interleaved (section 1c only: the other sections are skipped)")
    ap.add_argument("--rounds", type=int, default=3, help="--compare: interleaved rounds (the fastest counts; 'paired': the median of each round's ratio)")
    ap.add_argument("--head", default=None, help="--compare: the checkout on the HEAD side (default: this script's)")
    ap.add_argument("--year", action="store_true", help="also run the continuous year (minutes)")
    ap.add_argument("--year-controllers", default="ha,sac,model,spsa,oracle")
    ap.add_argument("--year-orbits", type=float, default=5560.0)
    a = ap.parse_args()
    t0 = time.perf_counter()
    scenarios = a.scenarios.split(",")
    if a.compare:
        compare(Path(a.compare).resolve(), scenarios, a.controllers.split(","), a.orbits, a.rounds, Path(a.head).resolve() if a.head else ROOT)
        print(f"\n(total {time.perf_counter() - t0:.0f} s; load average {os.getloadavg()[0]:.2f})")
        return 0
    per_day(scenarios, a.controllers.split(","), a.orbits)
    if a.baseline:
        baseline(Path(a.baseline), scenarios, a.controllers.split(","), a.orbits)
    thermal_accuracy(scenarios)
    if not a.skip_sweep:
        sweep_speedup(
            [int(n) for n in a.sweep_tasks.split(",")], a.sweep_controllers.split(","), "leo", [float(o) for o in a.sweep_orbits.split(",")], a.sweep_repeats
        )
    if a.year:
        year(a.year_controllers.split(","), a.year_orbits)
    print(f"\n(total {time.perf_counter() - t0:.0f} s; load average {os.getloadavg()[0]:.2f})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
