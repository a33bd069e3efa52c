"""Every ```python block in README.md and docs/*.md runs as written (extracted from the files, not copied).

Each block runs in a fresh interpreter, in a temporary folder holding a link to the checkout's
``scenarios/`` (so the paths the text uses resolve), with this checkout first on the path and a
time limit. A block that is not meant to run (a fragment, a sketch) is fenced as ```text, not ```python.
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
_FENCE = re.compile(r"^```python[ \t]*\n(.*?)^```[ \t]*$", re.M | re.S)
#: Seconds each block may take (the README's example flies a day of leo with two controllers).
TIME_LIMIT_S = 240


def python_blocks(path: Path) -> list[tuple[int, str]]:
    """``(line, code)`` of each ```python block in ``path`` (the line of its fence, 1-based)."""
    text = path.read_text(encoding="utf-8")
    return [(text[: m.start()].count("\n") + 1, m.group(1)) for m in _FENCE.finditer(text)]


def _documents() -> list[Path]:
    return [p for p in [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))] if p.is_file()]


BLOCKS = [(doc, line, code) for doc in _documents() for line, code in python_blocks(doc)]


def test_the_extractor_finds_blocks_and_only_python_ones(tmp_path):
    doc = tmp_path / "x.md"
    doc.write_text("text\n```python\nx = 1\n```\n\n```text\nnot = code\n```\n```python\ny = 2\n```\n", encoding="utf-8")
    assert python_blocks(doc) == [(2, "x = 1\n"), (9, "y = 2\n")]
    assert any(doc.name == "README.md" for doc, _, _ in BLOCKS), "README.md has no ```python block to run"


@pytest.mark.parametrize("doc, line, code", BLOCKS, ids=[f"{d.relative_to(ROOT)}:{n}" for d, n, _ in BLOCKS])
def test_python_block_runs_as_written(doc, line, code, tmp_path):
    (tmp_path / "scenarios").symlink_to(ROOT / "scenarios", target_is_directory=True)
    script = tmp_path / "block.py"
    script.write_text(code, encoding="utf-8")
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")]), "MPLBACKEND": "Agg"}
    proc = subprocess.run([sys.executable, str(script)], cwd=tmp_path, env=env, capture_output=True, text=True, timeout=TIME_LIMIT_S)
    assert proc.returncode == 0, f"{doc.name}:{line} fails as written:\n{proc.stderr[-3000:]}"
