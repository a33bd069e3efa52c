"""Shared fixtures: the tests run from any working folder (paths are the repository's)."""

from __future__ import annotations

from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(autouse=True)
def _repository_root(monkeypatch: pytest.MonkeyPatch) -> None:
    """Scenario paths in the tests (``scenarios/leo.yaml``) are relative to the repository root."""
    monkeypatch.chdir(ROOT)


@pytest.fixture(scope="session")
def root() -> Path:
    return ROOT


@pytest.fixture(scope="session")
def smoke_path() -> Path:
    return ROOT / "scenarios" / "smoke.yaml"


@pytest.fixture(scope="session")
def leo_path() -> Path:
    return ROOT / "scenarios" / "leo.yaml"
