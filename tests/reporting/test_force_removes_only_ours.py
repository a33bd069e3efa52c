"""``--force`` removes only the files mission wrote (its outputs log), never a user's file or a nested run (issue 24)."""

from __future__ import annotations

from mission.cli.benchmark import main as benchmark_main
from mission.files import OUTPUTS_LOG, logged_outputs, write_text
from mission.reporting.outdir import claim, run_state


def test_force_keeps_a_users_file_and_a_nested_run(tmp_path):
    out = tmp_path / "run"
    with claim(out, "run", command="mission run a.yaml"):
        write_text(out / "summary.csv", "old\n")
        write_text(out / "plots" / "old.png", "png")
    (out / "thesis.tex").write_text("precious")  # the user's, written beside the outputs
    with claim(out / "nested", "benchmark", command="mission benchmark b.yaml"):
        write_text(out / "nested" / "auc.csv", "auc\n")
    assert logged_outputs(out) == ["summary.csv", "plots/old.png"]  # the nested run logs in its own folder
    with claim(out, "run", force=True, command="mission run a.yaml --force") as again:
        assert sorted(again.kept) == ["nested", "thesis.tex"]
    assert not (out / "summary.csv").exists() and not (out / "plots").exists()  # ours: gone, with the folder it emptied
    assert (out / "thesis.tex").read_text() == "precious"
    assert (out / "nested" / "auc.csv").read_text() == "auc\n"


def test_a_log_entry_that_climbs_out_is_ignored(tmp_path):
    out = tmp_path / "run"
    victim = tmp_path / "victim.txt"
    victim.write_text("not mission's")
    with claim(out, "run"):
        write_text(out / "a.csv", "a\n")
    with open(out / OUTPUTS_LOG, "a") as log:  # a tampered log
        log.write("../victim.txt\n")
    claim(out, "run", force=True).release()
    assert victim.read_text() == "not mission's"


def test_the_command_with_force_names_what_it_kept(tmp_path, capsys):
    out = tmp_path / "run"
    argv = ["scenarios/smoke.yaml", "--trials", "2", "--controllers", "oracle", "--quiet", "--out", str(out)]
    assert benchmark_main(argv) == 0
    assert {"trials.csv", "auc.csv", "roc.png", "report.html"} <= set(logged_outputs(out))
    assert run_state(out) == "finished"
    (out / "notes.md").write_text("mine")
    capsys.readouterr()
    assert benchmark_main([*argv, "--force"]) == 0
    assert "note: --force kept 1 entries mission did not write" in capsys.readouterr().err
    assert (out / "notes.md").read_text() == "mine" and (out / "auc.csv").is_file()
