"""Atomic output files: whole or absent, with ordinary permissions."""

import os

import pytest

from mission.files import atomic_write, write_text


def test_written_files_have_ordinary_permissions(tmp_path):
    p = write_text(tmp_path / "a.txt", "hello")
    mask = os.umask(0)
    os.umask(mask)
    assert p.read_text() == "hello" and (p.stat().st_mode & 0o777) == (0o666 & ~mask)


def test_a_failed_write_leaves_nothing(tmp_path):
    def boom(path):
        path.write_text("half")
        raise RuntimeError("interrupted")

    with pytest.raises(RuntimeError):
        atomic_write(tmp_path / "b.csv", boom)
    assert list(tmp_path.iterdir()) == []
