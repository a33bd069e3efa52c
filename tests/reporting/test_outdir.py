"""Output folders are claimed: runs never mix, and --force replaces only a folder mission wrote (issue 12)."""

from __future__ import annotations

import subprocess
import sys

import pytest

from mission.errors import MissionError
from mission.files import write_text
from mission.reporting.outdir import MARKER, claim


def test_a_second_run_into_the_same_folder_is_refused_then_forced(tmp_path):
    out = tmp_path / "run"
    with claim(out, "run", command="mission run a.yaml"):
        write_text(out / "summary.csv", "x\n")
    with pytest.raises(MissionError, match=r"already holds the outputs of another run \(mission run a.yaml\); .*--force"):
        claim(out, "benchmark")
    with claim(out, "benchmark", force=True):
        pass
    assert [p.name for p in out.iterdir()] == [MARKER]  # the old run's files are gone, and the released lock too


def test_a_folder_being_written_is_refused(tmp_path):
    out = tmp_path / "busy"
    first = claim(out, "run")
    try:
        # Another process tries the same folder while the first holds its lock.
        code = (
            f"from mission.reporting.outdir import claim\nfrom mission.errors import MissionError\n"
            f"try:\n    claim({str(out)!r}, 'run', force=True)\nexcept MissionError as e:\n    print(e)\n"
        )
        proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
        assert "another mission command is writing there right now" in proc.stdout
    finally:
        first.release()
    claim(out, "run", force=True).release()  # free again once released


def test_files_mission_did_not_write_are_never_removed(tmp_path):
    out = tmp_path / "mine"
    out.mkdir()
    (out / "thesis.tex").write_text("precious")
    with pytest.raises(MissionError, match="holds files that mission did not write"):
        claim(out, "run", force=True)
    assert (out / "thesis.tex").read_text() == "precious"
    with pytest.raises(MissionError, match=r"is a file, not a folder"):
        claim(out / "thesis.tex", "run")


def test_resume_needs_a_folder_of_the_same_kind(tmp_path):
    with pytest.raises(MissionError, match=r"--resume .*: no such folder"):
        claim(tmp_path / "nothing", "sweep", resume=True)
    claim(tmp_path / "b", "benchmark").release()
    with pytest.raises(MissionError, match="not a sweep folder written by mission"):
        claim(tmp_path / "b", "sweep", resume=True)
    claim(tmp_path / "s", "sweep").release()
    claim(tmp_path / "s", "sweep", resume=True).release()


def test_the_cli_refuses_a_second_run_into_one_folder(tmp_path, root):
    out = tmp_path / "o"
    run = [sys.executable, "-m", "mission.run", "scenarios/smoke.yaml", "--orbits", "0.3", "--controllers", "oracle", "--quiet", "--out", str(out)]
    assert subprocess.run(run, capture_output=True, text=True, timeout=300, cwd=root).returncode == 0
    again = subprocess.run(run, capture_output=True, text=True, timeout=300, cwd=root)
    assert again.returncode == 2 and "already holds the outputs of another run" in again.stderr
    assert len(again.stderr.strip().splitlines()) == 1
    forced = subprocess.run([*run, "--force"], capture_output=True, text=True, timeout=300, cwd=root)
    assert forced.returncode == 0, forced.stderr
