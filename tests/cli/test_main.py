"""The `mission` command: every subcommand's help, --set, validate, unknown commands (issue 13)."""

from __future__ import annotations

import subprocess
import sys

import pytest
import yaml

from mission.cli.main import SUBCOMMANDS


def _mission(*args: str, cwd=None) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "mission", *args], capture_output=True, text=True, timeout=120, cwd=cwd)


def test_top_level_help_lists_every_subcommand():
    proc = _mission("--help")
    assert proc.returncode == 0
    for name in SUBCOMMANDS:
        assert f"\n  {name} " in proc.stdout
    assert "example:" in proc.stdout


@pytest.mark.parametrize("name", [n for n in SUBCOMMANDS if n != "reference"])
def test_each_subcommand_has_plain_text_help_with_an_example(name):
    proc = _mission(name, "--help")
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.startswith(f"usage: mission {name}")
    assert "example:" in proc.stdout and f"mission {name} " in proc.stdout.split("example:")[1]
    assert "``" not in proc.stdout and ":mod:" not in proc.stdout  # no reStructuredText markup in help
    if name in ("run", "source", "benchmark", "validate", "train"):
        assert "--set PATH=VALUE" in proc.stdout


def test_validate_prints_the_resolved_scenario_with_the_set_values():
    proc = _mission("validate", "scenarios/smoke.yaml", "--set", "thermal.oven.setpoint_C=31.5", "--set",
                    "mission.controllers=[ha]")
    assert proc.returncode == 0, proc.stderr
    resolved = yaml.safe_load(proc.stdout)
    assert resolved["thermal"]["oven"]["setpoint_C"] == 31.5 and resolved["mission"]["controllers"] == ["ha"]
    assert resolved["power"]["capacity_Wh"] > 0  # every default filled in


@pytest.mark.parametrize("args, message", [
    (("validate", "scenarios/smoke.yaml", "--set", "power.capacity_W=80"), "did you mean 'capacity_Wh'?"),
    (("validate", "scenarios/smoke.yaml", "--set", "power.capacity_Wh"), "write PATH=VALUE"),
    (("validate", "scenarios/smoke.yaml", "--set", "power.capacity_Wh=-1"), "power.capacity_Wh=-1.0: must be > 0"),
    (("rnu", "scenarios/smoke.yaml"), "unknown command 'rnu' (did you mean 'run'?)"),
    (("run", "scenarios/smoke.yaml", "--controllers", ","), "a comma-separated list of controller names"),
])
def test_bad_input_is_one_line_and_exit_2(args, message):
    proc = _mission(*args)
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and message in lines[0] and "Traceback" not in proc.stderr


def test_set_reaches_the_run(tmp_path):
    out = tmp_path / "run"
    proc = _mission("run", "scenarios/smoke.yaml", "--orbits", "0.5", "--controllers", "oracle", "--quiet", "--out", str(out),
                    "--set", "thermal.oven.setpoint_C=31")
    assert proc.returncode == 0, proc.stderr
    assert yaml.safe_load((out / "scenario.resolved.yaml").read_text())["thermal"]["oven"]["setpoint_C"] == 31.0


def test_reference_prints_the_table_and_survives_a_closed_pipe():
    proc = subprocess.run(f"{sys.executable} -m mission reference | head -n 2", shell=True, capture_output=True, text=True,
                          timeout=60)
    assert proc.stdout.splitlines()[0].startswith("| field | type | default | meaning |")
    assert "Traceback" not in proc.stderr and "BrokenPipe" not in proc.stderr
