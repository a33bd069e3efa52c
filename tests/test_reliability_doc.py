"""Every test that docs/reliability.md cites exists (issue 24: the README's table cited files that had moved)."""

from __future__ import annotations

import ast
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DOC = ROOT / "docs" / "reliability.md"
_CITATION = re.compile(r"`(tests/[A-Za-z0-9_/]+\.py)(?:::([A-Za-z0-9_]+))?`")


def _citations() -> list[tuple[str, str | None]]:
    return [(m.group(1), m.group(2)) for m in _CITATION.finditer(DOC.read_text(encoding="utf-8"))]


def test_the_document_cites_tests():
    assert len(_citations()) >= 30


def test_every_cited_test_file_and_function_exists():
    missing = []
    for path, name in _citations():
        file = ROOT / path
        if not file.is_file():
            missing.append(path)
            continue
        if name is not None:
            tree = ast.parse(file.read_text(encoding="utf-8"))
            names = {n.name for n in ast.walk(tree) if isinstance(n, ast.FunctionDef)}
            if name not in names:
                missing.append(f"{path}::{name}")
    assert not missing, f"docs/reliability.md cites tests that do not exist: {missing}"
