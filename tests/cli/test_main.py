"""The `mission` command: every subcommand's help, --set, validate, unknown commands (issue 13)."""

from __future__ import annotations

import json
import re
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from mission.cli.main import SUBCOMMANDS

ROOT = Path(__file__).resolve().parents[2]


def _mission(*args: str, cwd=None) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "mission", *args], capture_output=True, text=True, timeout=120, cwd=cwd)


def test_top_level_help_lists_every_subcommand():
    proc = _mission("--help")
    assert proc.returncode == 0
    for name in SUBCOMMANDS:
        assert f"\n  {name} " in proc.stdout
    assert "example:" in proc.stdout


@pytest.mark.parametrize("name", list(SUBCOMMANDS))
def test_each_subcommand_has_plain_text_help_with_an_example(name):
    proc = _mission(name, "--help")
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.startswith(f"usage: python -m mission {name}")  # the form typed (_mission runs python -m)
    assert "example:" in proc.stdout and f"mission {name} " in proc.stdout.split("example:")[1]
    assert "``" not in proc.stdout and ":mod:" not in proc.stdout  # no reStructuredText markup in help
    if name in ("run", "source", "benchmark", "validate", "train"):
        assert "--set PATH=VALUE" in proc.stdout


def test_validate_prints_the_resolved_scenario_with_the_set_values():
    proc = _mission("validate", "scenarios/smoke.yaml", "--resolved", "--set", "thermal.oven.setpoint_C=31.5", "--set", "mission.controllers=[ha]")
    assert proc.returncode == 0, proc.stderr
    resolved = yaml.safe_load(proc.stdout)
    assert resolved["thermal"]["oven"]["setpoint_C"] == 31.5 and resolved["mission"]["controllers"] == ["ha"]
    assert resolved["power"]["capacity_Wh"] > 0  # every default filled in


@pytest.mark.parametrize(
    "args, message",
    [
        (("validate", "scenarios/smoke.yaml", "--set", "power.capacity_W=80"), "did you mean 'capacity_Wh'?"),
        (("validate", "scenarios/smoke.yaml", "--set", "power.capacity_Wh"), "write PATH=VALUE"),
        (("validate", "scenarios/smoke.yaml", "--set", "power.capacity_Wh=-1"), "power.capacity_Wh=-1.0: must be > 0"),
        (("rnu", "scenarios/smoke.yaml"), "unknown command 'rnu' (did you mean 'run'?)"),
        (("run", "scenarios/smoke.yaml", "--controllers", ","), "a comma-separated list of controller names"),
    ],
)
def test_bad_input_is_one_line_and_exit_2(args, message):
    proc = _mission(*args)
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and message in lines[0] and "Traceback" not in proc.stderr


def test_set_reaches_the_run(tmp_path):
    out = tmp_path / "run"
    proc = _mission(
        "run", "scenarios/smoke.yaml", "--orbits", "0.5", "--controllers", "oracle", "--quiet", "--out", str(out), "--set", "thermal.oven.setpoint_C=31"
    )
    assert proc.returncode == 0, proc.stderr
    assert yaml.safe_load((out / "scenario.resolved.yaml").read_text())["thermal"]["oven"]["setpoint_C"] == 31.0


def test_reference_prints_the_table_and_survives_a_closed_pipe():
    proc = subprocess.run(f"{sys.executable} -m mission reference | head -n 2", shell=True, capture_output=True, text=True, timeout=60)
    assert proc.stdout.splitlines()[0].startswith("| field | type | default | meaning |")
    assert "Traceback" not in proc.stderr and "BrokenPipe" not in proc.stderr


# --- issue 23: CLI text ---------------------------------------------------------------------------------------


def _option_helps(text: str) -> dict[str, str]:
    """``--option`` -> its help text, unwrapped, from argparse's help output."""
    out: dict[str, str] = {}
    current = None
    for line in text.splitlines():
        m = re.match(r"^  (-\w, )?(--[\w-]+)", line)
        if m:
            current = m.group(2)
            out[current] = line
        elif current and line.startswith("    "):
            out[current] += " " + line.strip()
        else:
            current = None
    return out


@pytest.mark.parametrize("name", list(SUBCOMMANDS))
def test_help_names_each_default_once_and_never_none(name):
    text = _mission(name, "--help").stdout
    assert "(default: None)" not in text and "(default: False)" not in text and "(default: [])" not in text
    for option, help_text in _option_helps(text).items():
        assert help_text.lower().count("(default") <= 1, (option, help_text)


def test_reference_help_is_whole_and_requires_nothing():
    proc = _mission("reference", "--help")
    assert proc.returncode == 0
    description = proc.stdout.split("\n\n")[1]
    assert description.rstrip().endswith("."), description  # a whole sentence, not the docstring's third line
    assert "required" not in proc.stdout and "[--reference | --update-readme FILE]" in proc.stdout


def test_top_level_help_lists_version():
    proc = _mission("--help")
    assert "--version" in proc.stdout
    version = _mission("--version")
    assert version.returncode == 0 and version.stdout.startswith("mission ")


@pytest.mark.parametrize(
    "args, hint",
    [
        (("benchmark", "scenarios/smoke.yaml", "--trails", "3"), "unrecognized option --trails (did you mean --trials?)"),
        (("run", "scenarios/smoke.yaml", "--controler", "ha"), "(did you mean --controllers?)"),
        (("run", "scenarios/smoke.yaml", "--xyzzy"), "unrecognized option --xyzzy; see python -m mission run --help"),
    ],
)
def test_a_mistyped_option_says_which_one_was_meant(args, hint):
    proc = _mission(*args)
    lines = proc.stderr.strip().splitlines()
    assert proc.returncode == 2 and len(lines) == 1 and hint in lines[0], proc.stderr


def test_validate_says_valid_in_a_few_lines():
    proc = _mission("validate", "scenarios/leo.yaml", "--set", "thermal.oven.setpoint_C=30")
    assert proc.returncode == 0, proc.stderr
    lines = proc.stdout.strip().splitlines()
    assert lines[0] == "scenarios/leo.yaml: valid scenario 'leo'" and len(lines) <= 6
    assert "thermal.oven.setpoint_C=30" in proc.stdout and "--resolved" in lines[-1]
    quiet = _mission("validate", "scenarios/leo.yaml", "--quiet")
    assert quiet.stdout.strip().splitlines() == [lines[0]]


def test_messages_name_the_command_as_it_was_typed(tmp_path):
    from mission.invocation import command

    assert command("train", argv0="/venv/bin/mission") == "mission train"
    assert command("train", argv0="/src/mission/__main__.py") == "python -m mission train"
    assert command("run", argv0="/src/mission/run.py") == "python -m mission.run"
    assert command("train", argv0="/src/mission/run.py") == "mission train"
    proc = _mission("run")  # no scenario: the message's example is the form the user typed
    assert proc.returncode == 2 and "e.g. python -m mission run scenarios/leo.yaml" in proc.stderr
    out = tmp_path / "run"
    proc = _mission("run", "scenarios/smoke.yaml", "--orbits", "0.2", "--controllers", "oracle", "--quiet", "--out", str(out))
    assert proc.returncode == 0, proc.stderr
    recorded = json.loads((out / "provenance.json").read_text())["command"]
    assert recorded.startswith("python -m mission run scenarios/smoke.yaml"), recorded
    assert "mission.run" not in recorded


def test_quiet_prints_no_progress_and_the_summary_has_units(tmp_path):
    proc = _mission("run", "scenarios/smoke.yaml", "--orbits", "0.2", "--controllers", "oracle", "--quiet", "--out", str(tmp_path / "run"))
    assert proc.returncode == 0, proc.stderr
    assert proc.stderr.strip() == "", proc.stderr  # no "propagating N orbits", no bar
    header, row = proc.stdout.splitlines()[:2]
    assert "uptime" in header and "%" in row  # fractions as percentages, times with units (not 1168.8660)
    assert ": 0.0 sim-days/s" not in proc.stdout and "sim-days/s" in proc.stdout  # a short run's speed, not rounded to 0


def test_a_mismatched_policys_hint_never_overwrites_it(tmp_path):
    from mission.controllers.config import SACMissionConfig
    from mission.controllers.sac import Policy
    from mission.controllers.sac_mission import check_mission_policy
    from mission.errors import ModelFileError

    mine = tmp_path / "my_policy.safetensors"
    with pytest.raises(ModelFileError) as err:
        check_mission_policy(Policy((), {"agent": "sac"}), SACMissionConfig(), mine)
    message = str(err.value)
    assert "--export NEW.safetensors" in message and "controllers.sac_mission.model_path" in message
    assert f"--export {mine}" not in message and "--agent sac_mission" in message
    assert "python -m" not in message


@pytest.mark.parametrize("name, folder", [("Мо-цзы", "Мо-цзы"), ("墨子号 test", "墨子号-test"), ("🛰️", None)])
def test_a_scenario_name_in_any_script_is_a_label_with_a_slug_folder(name, folder, tmp_path):
    from mission.scenario import folder_name

    proc = _mission("validate", "scenarios/smoke.yaml", "--set", f"name={name}", "--quiet")
    assert proc.returncode == 0, proc.stderr
    assert f"valid scenario {name!r}" in proc.stdout
    slug = folder_name(name)
    assert slug == folder if folder else re.fullmatch(r"scenario-[0-9a-f]{8}", slug)
    run = _mission(
        "run", str(ROOT / "scenarios" / "smoke.yaml"), "--set", f"name={name}", "--orbits", "0.1", "--controllers", "oracle", "--quiet", cwd=tmp_path
    )
    assert run.returncode == 0, run.stderr
    made = [p.name for p in (tmp_path / "reports").iterdir()]
    assert made == [slug]


@pytest.mark.parametrize("name, why", [("a/b", "no '/'"), ("..", "no leading '.'"), ("x\ty", "control"), (" ", "short name")])
def test_a_name_that_could_leave_its_folder_is_refused_in_one_line(name, why):
    proc = _mission("validate", "scenarios/smoke.yaml", "--set", f"name={json.dumps(name)}")
    lines = proc.stderr.strip().splitlines()
    assert proc.returncode == 2 and len(lines) == 1 and why in lines[0] and "name=" in lines[0], proc.stderr


def test_train_ends_with_a_readable_summary_not_a_json_dict():
    from mission.cli.train import _summary

    text = _summary({"steps": 150000, "best_eval_auc": 0.9123, "out": "reports/leo/train-x"})
    assert text.splitlines() == ["training finished:", "  steps: 150000", "  best evaluation AUC: 0.9123", "  run folder: reports/leo/train-x"]
    assert "{" not in text
