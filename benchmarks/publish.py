"""Published tables that stay true: regenerate every marked table in README.md and docs/*.md, or check them.

    python benchmarks/publish.py                  # rerun every marked table's command, write the tables in place
    python benchmarks/publish.py --check          # rerun them, write nothing, list each published number HEAD changed
    python benchmarks/publish.py --list           # the marked tables and their commands, nothing run
    python benchmarks/publish.py --only NAME ...  # just these tables (by name); --files FILE ... just these files

A table is published between two markers (see docs/publishing.md)::

    <!-- table:mission_leo cmd="python benchmarks/mission_scenarios.py --scenarios leo" -->
    | scenario | controller | uptime | ...
    |---|---|---|
    | leo | ha | 0.947 [0.943, 0.951] | ...
    <!-- /table -->

``cmd`` runs from the repository root (``python`` is this interpreter, the checkout first on
``PYTHONPATH``; a shell line, so pipes work); the first Markdown table it prints (its ``|`` lines)
replaces what lies between the markers. Optional attributes: ``rows="REGEX"`` keeps the body
rows that match (the header always stays), ``timeout="SECONDS"`` (default 3600).

``--check`` compares cell by cell, as printed (to the printed digits): a cell whose text
differs is listed with its file, line, table, row (its first cells) and column, old -> new;
rows that appear or vanish are listed too. Exit status: 0 when every table matches, 1 when a
published number no longer matches HEAD, 2 when a command fails or a marker is malformed.
"""

from __future__ import annotations

import argparse
import os
import re
import shlex
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
OPEN = re.compile(r"^<!--\s*table:(?P<name>[\w.-]+)(?P<attrs>(?:\s+\w+=\"[^\"]*\")*)\s*-->\s*$")
CLOSE = re.compile(r"^<!--\s*/table\s*-->\s*$")
ATTR = re.compile(r"(\w+)=\"([^\"]*)\"")
DEFAULT_TIMEOUT_S = 3600


@dataclass
class Block:
    """One marked table: where it is, its command and options, and the lines now between its markers."""

    path: Path
    name: str
    line: int  #: the line of its opening marker, 1-based
    cmd: str
    rows: str | None
    timeout_s: float
    body: list[str]
    start: int  #: index of the first line after the opening marker
    end: int  #: index of the closing marker


class PublishError(Exception):
    """A malformed marker or a command that failed: one line naming the file, line and table."""


def documents(root: Path = ROOT) -> list[Path]:
    """README.md and every docs/*.md: the files that publish tables."""
    return [p for p in [root / "README.md", *sorted((root / "docs").glob("*.md"))] if p.is_file()]


def find_blocks(path: Path) -> list[Block]:
    """The marked tables of one Markdown file, in order."""
    lines = path.read_text(encoding="utf-8").splitlines()
    blocks, i, fenced = [], 0, False
    while i < len(lines):
        if lines[i].lstrip().startswith("```"):
            fenced = not fenced  # a marker shown inside a code block is an example, not a table
        m = None if fenced else OPEN.match(lines[i])
        if m is None:
            if not fenced and lines[i].lstrip().startswith("<!-- table:"):
                raise PublishError(f'{path}:{i + 1}: a table marker must read <!-- table:NAME cmd="..." -->')
            i += 1
            continue
        attrs = dict(ATTR.findall(m.group("attrs")))
        where = f"{path}:{i + 1}: table {m.group('name')}"
        if "cmd" not in attrs:
            raise PublishError(f'{where}: no cmd="..." in its marker')
        unknown = set(attrs) - {"cmd", "rows", "timeout"}
        if unknown:
            raise PublishError(f"{where}: unknown attribute(s) {', '.join(sorted(unknown))}; use cmd, rows, timeout")
        end = next((j for j in range(i + 1, len(lines)) if CLOSE.match(lines[j]) or OPEN.match(lines[j])), None)
        if end is None or not CLOSE.match(lines[end]):
            raise PublishError(f"{where}: no <!-- /table --> before the next table or the end of the file")
        try:
            timeout = float(attrs.get("timeout", DEFAULT_TIMEOUT_S))
        except ValueError:
            raise PublishError(f'{where}: timeout="{attrs["timeout"]}" is not a number of seconds') from None
        blocks.append(Block(path, m.group("name"), i + 1, attrs["cmd"], attrs.get("rows"), timeout, lines[i + 1 : end], i + 1, end))
        i = end + 1
    return blocks


def markdown_table(text: str) -> list[str]:
    """The first Markdown table in ``text``: its consecutive lines that start with ``|``."""
    out: list[str] = []
    for line in text.splitlines():
        if line.lstrip().startswith("|"):
            out.append(line.strip())
        elif out:
            break
    return out


def cells(line: str) -> list[str]:
    """A table row's cells, stripped (``| a | b |`` -> ``["a", "b"]``)."""
    return [c.strip() for c in line.strip().strip("|").split("|")]


def _is_rule(line: str) -> bool:
    return bool(re.fullmatch(r"\|?\s*:?-{3,}:?\s*(\|\s*:?-{3,}:?\s*)*\|?", line.strip()))


def run_block(block: Block, root: Path = ROOT) -> list[str]:
    """Run the block's command and return the table it prints (filtered by ``rows``)."""
    cmd = block.cmd
    if cmd.startswith("python "):
        cmd = shlex.quote(sys.executable) + cmd[len("python") :]
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(p for p in [str(root), os.environ.get("PYTHONPATH", "")] if p), "MPLBACKEND": "Agg"}
    where = f"{block.path.relative_to(root) if block.path.is_relative_to(root) else block.path}:{block.line}: table {block.name}"
    try:
        proc = subprocess.run(cmd, shell=True, cwd=root, env=env, capture_output=True, text=True, timeout=block.timeout_s)
    except subprocess.TimeoutExpired:
        raise PublishError(f"{where}: `{block.cmd}` ran past {block.timeout_s:g} s") from None
    if proc.returncode != 0:
        last = (proc.stderr.strip().splitlines() or ["(no message)"])[-1]
        raise PublishError(f"{where}: `{block.cmd}` exited {proc.returncode}: {last}")
    table = markdown_table(proc.stdout)
    if len(table) < 2:
        raise PublishError(f"{where}: `{block.cmd}` printed no Markdown table")
    if block.rows:
        keep = re.compile(block.rows)
        head = table[:2] if _is_rule(table[1]) else table[:1]
        table = head + [r for r in table[len(head) :] if keep.search(r)]
    return table


def differences(block: Block, new: list[str]) -> list[str]:
    """Each published cell that ``new`` prints differently, as one line (empty when the table matches)."""
    where = f"{block.path.name}:{block.line} {block.name}"
    old_rows = [r for r in block.body if r.strip().startswith("|")]
    if not old_rows:
        return [f"{where}: nothing published yet (run publish.py to write it)"]
    header = cells(old_rows[0])
    if cells(new[0]) != header:
        return [f"{where}: the header changed: {' | '.join(header)} -> {' | '.join(cells(new[0]))}"]

    def keyed(rows: list[str]) -> dict[tuple[str, ...], list[str]]:
        body = [cells(r) for r in rows[1:] if not _is_rule(r)]
        width = 1
        while width < len(header) and len({tuple(c[:width]) for c in body}) < len(body):
            width += 1  # the fewest first cells that tell the rows apart (scenario, controller)
        return {tuple(c[:width]): c for c in body}

    old, fresh = keyed(old_rows), keyed(new)
    out = []
    for key, row in old.items():
        label = " / ".join(key)
        if key not in fresh:
            out.append(f"{where}: row {label}: no longer printed")
            continue
        for col, (a, b) in enumerate(zip(row, fresh[key], strict=False)):
            if a != b:
                name = header[col] if col < len(header) else f"column {col + 1}"
                out.append(f"{where}: row {label}, {name}: {a} -> {b}")
    out += [f"{where}: row {' / '.join(key)}: new (not published)" for key in fresh if key not in old]
    return out


def write_block(block: Block, new: list[str]) -> None:
    """Replace the lines between the block's markers with ``new`` (the markers stay)."""
    lines = block.path.read_text(encoding="utf-8").splitlines(keepends=True)
    # Find the block again (an earlier block of the same file may have changed length since it was read).
    here = next(b for b in find_blocks(block.path) if b.name == block.name)
    lines[here.start : here.end] = [row + "\n" for row in new]
    block.path.write_text("".join(lines), encoding="utf-8")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    parser.add_argument("--check", action="store_true", help="write nothing; list each published number HEAD changed")
    parser.add_argument("--list", action="store_true", help="list the marked tables and their commands; run nothing")
    parser.add_argument("--only", nargs="+", metavar="NAME", help="only these tables")
    parser.add_argument("--files", nargs="+", type=Path, metavar="FILE", help="only these Markdown files")
    args = parser.parse_args(argv)
    try:
        blocks = selected_blocks(args.files, args.only)
    except (PublishError, OSError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    if args.list or not blocks:
        for b in blocks:
            print(f"{b.path.relative_to(ROOT) if b.path.is_relative_to(ROOT) else b.path}:{b.line}  {b.name}  {b.cmd}")
        if not blocks:
            print("no marked tables (see docs/publishing.md)")
        return 0
    return publish(blocks, args.check)


def selected_blocks(files: list[Path] | None, only: list[str] | None) -> list[Block]:
    """The marked tables of ``files`` (default: every document), only those named ``only`` if given.

    Raises:
        PublishError: two tables of a file share a name, or ``only`` names a table there is not.
    """
    paths = [p.resolve() for p in files] if files else documents()
    blocks = [b for f in paths for b in find_blocks(f)]
    seen: dict[tuple[Path, str], int] = {}
    for b in blocks:
        if (b.path, b.name) in seen:
            raise PublishError(
                f"{b.path}:{b.line}: a second table named {b.name} (the first is at line {seen[(b.path, b.name)]}); give each table of a file its own name"
            )
        seen[(b.path, b.name)] = b.line
    if only:
        missing = set(only) - {b.name for b in blocks}
        if missing:
            raise PublishError(f"no marked table named {', '.join(sorted(missing))}; --list shows them")
        blocks = [b for b in blocks if b.name in only]
    return blocks


def publish(blocks: list[Block], check: bool) -> int:
    """Run each block's command; write the changed tables (``check``: list the changed values). The exit code."""
    changed: list[str] = []
    failed = 0
    for b in blocks:
        t0 = time.perf_counter()
        try:
            new = run_block(b)
        except PublishError as exc:
            print(f"error: {exc}", file=sys.stderr)
            failed += 1
            continue
        diff = differences(b, new)
        took = time.perf_counter() - t0
        if check:
            changed += diff
            print(f"{'ok      ' if not diff else 'CHANGED '} {b.path.name}:{b.line} {b.name} ({took:.0f} s)")
            for line in diff:
                print(f"  {line}")
        else:
            if diff:
                write_block(b, new)
            print(f"{'wrote   ' if diff else 'same    '} {b.path.name}:{b.line} {b.name} ({took:.0f} s)")
    if failed:
        return 2
    if check and changed:
        print(f"{len(changed)} published value(s) no longer match HEAD: run python benchmarks/publish.py to update them")
        return 1
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
