"""benchmarks/publish.py: marked tables regenerated in place, and --check naming each published cell that moved."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
_spec = importlib.util.spec_from_file_location("publish", ROOT / "benchmarks" / "publish.py")
assert _spec is not None and _spec.loader is not None, "benchmarks/publish.py is missing"
publish = importlib.util.module_from_spec(_spec)
sys.modules["publish"] = publish
_spec.loader.exec_module(publish)


def test_markers_in_the_docs_are_well_formed():
    for doc in publish.documents():
        names = [b.name for b in publish.find_blocks(doc)]
        assert len(names) == len(set(names)), doc


def test_a_marked_table_is_written_in_place_and_checked_cell_by_cell(tmp_path, capsys):
    doc = tmp_path / "results.md"
    script = tmp_path / "table.py"
    script.write_text(
        "import sys\nprint('measuring ...')\nprint('| scenario | controller | uptime |')\nprint('|---|---|---|')\n"
        "print('| leo | ha | 0.908 |')\nprint(f'| leo | model | {sys.argv[1]} |')\nprint()\nprint('done')\n"
    )
    doc.write_text(
        '# Results\n\n```text\n<!-- table:mission cmd="shown only" -->\n```\n\n'
        f'<!-- table:mission cmd="python {script} 0.943" -->\n<!-- /table -->\n\nAfter.\n',
        encoding="utf-8",
    )
    [block] = publish.find_blocks(doc)  # the fenced example is text, not a table
    assert block.name == "mission" and block.body == []
    assert publish.main(["--files", str(doc), "--check"]) == 1  # nothing published yet
    assert publish.main(["--files", str(doc)]) == 0
    text = doc.read_text()
    assert "| leo | model | 0.943 |\n<!-- /table -->\n\nAfter." in text and "measuring" not in text and "done" not in text
    assert publish.main(["--files", str(doc), "--check"]) == 0
    # HEAD now prints 0.948 for the model row: --check names the file, table, row, column and both values.
    doc.write_text(text.replace(f"{script} 0.943", f"{script} 0.948"))
    capsys.readouterr()
    assert publish.main(["--files", str(doc), "--check"]) == 1
    out = capsys.readouterr().out
    assert "results.md:" in out and "mission: row leo / model, uptime: 0.943 -> 0.948" in out
    assert "row leo / ha" not in out
    assert "0.943" in doc.read_text()  # --check writes nothing


def test_rows_filter_and_failures_are_one_line(tmp_path, capsys):
    script = tmp_path / "table.py"
    script.write_text("print('| a | b |')\nprint('|---|---|')\nprint('| leo | 1 |')\nprint('| iss | 2 |')\n")
    doc = tmp_path / "d.md"
    doc.write_text(
        f'<!-- table:t cmd="python {script}" rows="^\\| leo" -->\n<!-- /table -->\n'
        f"<!-- table:bad cmd=\"python -c 'import sys; sys.exit(3)'\" -->\n<!-- /table -->\n",
        encoding="utf-8",
    )
    assert publish.main(["--files", str(doc)]) == 2  # one command failed
    assert "| leo | 1 |" in doc.read_text() and "| iss |" not in doc.read_text()
    err = capsys.readouterr().err
    assert "table bad" in err and "exited 3" in err


@pytest.mark.parametrize(
    "text, message",
    [
        ("<!-- table:t -->\n<!-- /table -->\n", 'no cmd="..."'),
        ('<!-- table:t cmd="x" -->\n| a |\n', "no <!-- /table -->"),
        ('<!-- table:t cmd="x" colour="red" -->\n<!-- /table -->\n', "unknown attribute(s) colour"),
    ],
)
def test_a_malformed_marker_names_the_file_and_line(tmp_path, text, message):
    doc = tmp_path / "d.md"
    doc.write_text("intro\n" + text, encoding="utf-8")
    with pytest.raises(publish.PublishError) as err:
        publish.find_blocks(doc)
    assert str(err.value).startswith(f"{doc}:2: table t: ") and message in str(err.value)
