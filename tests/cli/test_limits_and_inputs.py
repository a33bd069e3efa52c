"""Bounds before work and the smaller hostile inputs of issue 24: one line, before anything runs."""

from __future__ import annotations

import time

import pytest

from mission.cli.benchmark import main as benchmark_main
from mission.cli.run import main as run_main
from mission.cli.validate import main as validate_main
from mission.limits import MAX_STEPS, MAX_TRIAL_ROWS, MAX_VARIANTS

GRID_PATHS = [
    "benchmark.start.start_lateral_max_um",
    "benchmark.start.start_axial_max_um",
    "power.capacity_Wh",
    "power.base_load_W",
    "monitor.interval_s",
    "monitor.gate_s",
    "schedule.retry_s",
    "schedule.pass_guard_s",
    "thermal.oven.max_power_W",
    "disturbances.relaxation_time_h",
]


def _line(capsys) -> str:
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1, err
    return err[0]


def test_a_grid_of_ten_axes_of_ten_values_is_refused_before_any_work(tmp_path, capsys):
    grid = "".join(f"    - {{path: {p}, values: [{', '.join(str(10 + i) for i in range(10))}]}}\n" for p in GRID_PATHS)
    path = tmp_path / "grid.yaml"
    path.write_text(f"name: grid\nsweep:\n  grid:\n{grid}")
    t0 = time.monotonic()
    assert run_main([str(path), "--workers", "0", "--out", str(tmp_path / "o")]) == 2
    line = _line(capsys)
    assert "sweep variants" in line and f"{MAX_VARIANTS:.3g}" in line and "--no-limits" in line
    assert time.monotonic() - t0 < 10
    assert not (tmp_path / "o").exists()


def test_a_mission_of_too_many_steps_is_refused(tmp_path, capsys):
    assert run_main(["scenarios/smoke.yaml", "--orbits", "55000", "--set", "mission.step_s=1", "--out", str(tmp_path / "o")]) == 2
    line = _line(capsys)
    assert "engine steps of one mission" in line and f"{MAX_STEPS:.3g}" in line
    assert not (tmp_path / "o").exists()


def test_a_million_trials_of_every_controller_is_refused(tmp_path, capsys):
    assert benchmark_main(["scenarios/smoke.yaml", "--trials", "1000000", "--out", str(tmp_path / "o")]) == 2
    line = _line(capsys)
    assert "benchmark rows (1000000 trials x" in line and f"{MAX_TRIAL_ROWS:.3g}" in line


@pytest.mark.parametrize("where", ["--set", "file"])
def test_an_integer_of_4301_digits_is_one_line(tmp_path, capsys, where):
    digits = "7" * 4301
    if where == "--set":
        code = validate_main(["scenarios/smoke.yaml", "--quiet", "--set", f"seed={digits}"])
    else:
        path = tmp_path / "big.yaml"
        path.write_text(f"seed: {digits}\n")
        code = validate_main([str(path), "--quiet"])
    assert code == 2
    line = _line(capsys)
    assert line.startswith("error: ") and ("cannot be read" in line or "expected a whole number" in line) and len(line) < 300


def test_an_empty_out_is_refused(capsys):
    assert run_main(["scenarios/smoke.yaml", "--orbits", "0.1", "--out", ""]) == 2
    assert "--out '': an empty folder name" in _line(capsys)


def test_a_long_plan_is_announced_within_two_seconds(tmp_path):
    """A sweep of 2000+ tasks takes seconds to plan: a line says so at once (it used to be silent)."""
    import os
    import subprocess
    import sys
    from pathlib import Path

    root = Path(__file__).resolve().parents[2]
    # The bound is the start-up of the same command that stops right after reading the scenario
    # (``validate``), measured here and now, plus 2 s: a loaded machine slows both alike.
    t0 = time.monotonic()
    subprocess.run([sys.executable, "-m", "mission", "validate", "scenarios/smoke.yaml"], cwd=root, capture_output=True, check=True)
    startup = time.monotonic() - t0
    proc = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "mission",
            "run",
            "scenarios/smoke.yaml",
            "--orbits",
            "0.1",
            "--seeds",
            "1500",
            "--controllers",
            "oracle,ha",
            "--workers",
            "0",
            "--out",
            str(tmp_path / "s"),
        ],
        cwd=root,
        stderr=subprocess.PIPE,
        text=True,
        env=os.environ.copy(),
    )
    try:
        t0 = time.monotonic()
        assert proc.stderr is not None
        first = proc.stderr.readline()
        took = time.monotonic() - t0
    finally:
        proc.kill()
        proc.communicate()
    assert "planning 3000 tasks" in first
    assert took < startup + 2.0, f"{took:.1f} s (the start-up alone: {startup:.1f} s)"
