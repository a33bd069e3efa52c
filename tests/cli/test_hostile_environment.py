"""The smaller hostile inputs of issue 24, item 7: each one line (or a clean run), never a traceback."""

from __future__ import annotations

import errno
import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from mission.cli.benchmark import main as benchmark_main
from mission.cli.validate import main as validate_main
from mission.files import os_error_fix
from mission.reporting.outdir import run_state

ROOT = Path(__file__).resolve().parents[2]


def _mission(*args: str, env: dict | None = None, timeout: float = 300) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "mission", *args], cwd=ROOT, capture_output=True, text=True, timeout=timeout, env={**os.environ, **(env or {})}
    )


def test_unicode_paths_and_units_on_an_ascii_terminal(tmp_path):
    folder = tmp_path / "données"
    folder.mkdir()
    scenario = folder / "s.yaml"
    scenario.write_text((ROOT / "scenarios" / "smoke.yaml").read_text())
    ascii_out = {"PYTHONIOENCODING": "ascii"}
    shown = _mission("validate", str(scenario), "--quiet", env=ascii_out)  # the path, on stdout
    assert shown.returncode == 0 and "Traceback" not in shown.stderr, shown.stderr
    assert "donn\\xe9es" in shown.stdout
    refused = _mission("validate", str(scenario), "--set", "source.crystal.poling_period_um=20", env=ascii_out)
    assert refused.returncode == 2 and "Traceback" not in refused.stderr, refused.stderr
    assert len(refused.stderr.strip().splitlines()) == 1 and "phase-matches" in refused.stderr  # its "°C" escaped


def test_a_c_locale_and_a_bad_mplbackend_still_write_every_output(tmp_path):
    out = tmp_path / "résultats"
    env = {"PYTHONUTF8": "0", "LC_ALL": "C", "LANG": "C", "PYTHONCOERCECLOCALE": "0", "MPLBACKEND": "bad"}
    ran = _mission("benchmark", "scenarios/smoke.yaml", "--trials", "2", "--controllers", "oracle", "--out", str(out), env=env)
    assert ran.returncode == 0 and "Traceback" not in ran.stderr, ran.stderr
    assert (out / "auc.csv").is_file() and (out / "roc.png").stat().st_size > 1000


def test_two_commands_in_the_same_second_get_two_folders(tmp_path, monkeypatch, smoke_path):
    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr("mission.cli.benchmark.stamp", lambda: "20261218T120000Z")  # the same second, for sure
    argv = [str(smoke_path), "--trials", "2", "--controllers", "oracle", "--quiet"]
    assert benchmark_main(argv) == 0
    assert benchmark_main(argv) == 0
    made = sorted(p.name for p in (tmp_path / "reports" / "smoke").iterdir())
    assert made == ["benchmark-20261218T120000Z", "benchmark-20261218T120000Z-2"]
    assert all((tmp_path / "reports" / "smoke" / m / "auc.csv").is_file() for m in made)


def test_a_killed_run_is_marked_by_runs_and_compare(tmp_path):
    killed = tmp_path / "reports" / "killed"
    proc = subprocess.Popen(
        [sys.executable, "-m", "mission", "run", "scenarios/smoke.yaml", "--orbits", "2", "--controllers", "oracle,ha", "--quiet", "--out", str(killed)],
        cwd=ROOT,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    deadline = time.monotonic() + 240
    while not (killed / "timeline.parquet").exists() and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.02)
    os.kill(proc.pid, signal.SIGKILL)  # the tables are written, the figures and the page are not
    proc.wait(timeout=30)
    if proc.returncode == 0 or not (killed / "summary.csv").is_file():
        pytest.skip("the run was not caught between its tables and its end")
    assert run_state(killed) == "unfinished"
    index = _mission("runs", str(tmp_path / "reports"))
    rows = {line.split()[0]: line for line in index.stdout.splitlines() if line.strip()}
    assert "[UNFINISHED: killed or failed]" in rows["killed"], index.stdout
    compared = _mission("compare", str(killed), str(killed), "--out", str(tmp_path / "cmp"))
    assert compared.returncode == 0, compared.stderr
    assert f"note: {killed} is unfinished" in compared.stderr


def test_a_folder_or_a_pipe_given_as_the_scenario_is_named_as_such(tmp_path, capsys):
    assert validate_main([str(tmp_path)]) == 2
    assert "is a folder, not a file" in capsys.readouterr().err
    fifo = tmp_path / "pipe.yaml"
    os.mkfifo(fifo)
    assert validate_main([str(fifo)]) == 2
    assert "is not a regular file (a pipe" in capsys.readouterr().err


def test_a_read_only_folder_is_not_told_to_free_space():
    assert "read-only" in os_error_fix(OSError(errno.EROFS, "Read-only file system"))
    assert "read-only" in os_error_fix(PermissionError(errno.EACCES, "Permission denied"))
    assert "free some space" in os_error_fix(OSError(errno.ENOSPC, "No space left on device"))


def _tampered_policy(tmp_path: Path, edit) -> Path:
    src = ROOT / "mission" / "models" / "sac_leo.safetensors"
    dst = tmp_path / "p.safetensors"
    shutil.copy(src, dst)
    meta = json.loads(Path(str(src) + ".json").read_text())
    Path(str(dst) + ".json").write_text(edit(meta))
    return dst


@pytest.mark.parametrize(
    "edit, fragment",
    [
        (lambda m: json.dumps({**m, "mdp": {**m["mdp"], "t_step_s": "abc"}}), "mdp.t_step_s='abc', not a finite number"),
        (lambda m: json.dumps(m)[:-1] + ', "deep": ' + "[" * 100_000 + "]" * 100_000 + "}", "not valid JSON (RecursionError)"),
    ],
    ids=["mdp-not-a-number", "nested-100000-deep"],
)
def test_a_tampered_policy_sidecar_with_a_valid_sha_is_one_line(tmp_path, capsys, edit, fragment):
    policy = _tampered_policy(tmp_path, edit)
    code = benchmark_main(
        [
            "scenarios/smoke.yaml",
            "--trials",
            "1",
            "--controllers",
            "sac",
            "--quiet",
            "--set",
            f"controllers.sac.model_path={policy}",
            "--out",
            str(tmp_path / "o"),
        ]
    )
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1, err
    assert fragment in err[0]
