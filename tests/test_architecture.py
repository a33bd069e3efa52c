"""The layering a reader relies on, checked as a user would meet it (issue 8)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest


def _python(code: str, cwd=None) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120, cwd=cwd)


def test_the_scenario_type_is_cheap():
    # Config depends on nothing above it: reading a scenario loads no simulation framework or RL stack.
    proc = _python(
        "import sys, mission.scenario as s; s.load_scenario('scenarios/leo.yaml'); "
        "print(sorted(m for m in ('simpy', 'gymnasium', 'torch', 'stable_baselines3', 'pandas', 'scipy', "
        "'matplotlib') if m in sys.modules))"
    )
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip() == "[]"


def test_running_the_shipped_policy_needs_no_rl_stack(tmp_path):
    # From another folder (as after a wheel install): the default policy resolves to the package's copy,
    # and loading and running it imports neither torch, gymnasium nor stable-baselines3.
    code = (
        "import sys, numpy as np; from mission.controllers.config import SACConfig; "
        "from mission.controllers.sac import SACController; c = SACController.from_config(SACConfig()); "
        "a = c.policy.act(np.zeros(20)); assert a.shape == (3,) and np.all(np.abs(a) <= 1); "
        "print(sorted(m for m in ('torch', 'gymnasium', 'stable_baselines3') if m in sys.modules))"
    )
    proc = _python(code, cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip() == "[]"


@pytest.mark.parametrize(
    "code",
    [
        "import gymnasium as gym, mission; env = gym.make('mission/FiberAlign-v0')",
        "import gymnasium as gym; env = gym.make('mission:mission/FiberAlign-v0')",
        "import mission.rl, gymnasium as gym; env = gym.make('mission/FiberAlign-v0')",
    ],
)
def test_the_environment_is_registered_in_a_fresh_interpreter(code, tmp_path):
    pytest.importorskip("gymnasium")
    # Its default scenario is the embedded one, not a path relative to the working folder.
    proc = _python(code + "; obs, _ = env.reset(seed=1); assert obs.shape == (20,)", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr


def test_import_linter_contracts_hold(root):
    # The contracts in pyproject.toml (physics pure, configs at the bottom, layers); CI runs lint-imports too.
    lint = pytest.importorskip("importlinter")
    del lint
    proc = subprocess.run([sys.executable, "-m", "importlinter.cli", "--no-cache"], capture_output=True, text=True, timeout=300, cwd=root)
    if "No module named importlinter.cli" in proc.stderr:
        proc = subprocess.run(["lint-imports", "--no-cache"], capture_output=True, text=True, timeout=300, cwd=root)
    assert proc.returncode == 0, proc.stdout[-3000:]
    assert "BROKEN" not in proc.stdout


def _layers_contract(root: Path) -> dict:
    tomllib = pytest.importorskip("tomllib")
    config = tomllib.loads((root / "pyproject.toml").read_text())["tool"]["importlinter"]
    return next(c for c in config["contracts"] if c["type"] == "layers")


def test_the_layers_contract_places_every_module_of_mission(root):
    # A new package or top-level module must be given a layer, or the layering says nothing about it.
    import re

    placed = {name.strip() for layer in _layers_contract(root)["layers"] for name in re.split(r"[|:]", layer)}
    package = root / "mission"
    modules = {f"mission.{p.stem}" for p in package.glob("*.py") if p.stem != "__init__"}
    modules |= {f"mission.{p.parent.name}" for p in package.glob("*/__init__.py")}
    assert modules - placed == set()
    assert placed - modules == set()  # and it names nothing that is gone


#: Imports that exist only when a module runs as a script (``python -m mission.scenario``: the file runs
#: as ``__main__``, a module apart from ``mission.scenario``), so they close no cycle at run time.
ENTRY_POINT_EDGES = {("mission.scenario", "mission.cli.scenario"), ("mission.source.__main__", "mission.cli.source")}


def _import_cycles() -> list[list[str]]:
    """The strongly connected components (> 1 module) of mission's import graph (Tarjan).

    grimp's graph holds every import statement, those inside functions and under ``TYPE_CHECKING``
    included, so an import moved into a function to dodge a cycle still counts as one.
    """
    grimp = pytest.importorskip("grimp")
    graph = grimp.build_graph("mission", include_external_packages=False)
    adj = {m: {n for n in graph.find_modules_directly_imported_by(m) if (m, n) not in ENTRY_POINT_EDGES} for m in graph.modules}
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on: set[str] = set()
    out: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in adj[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))

    for m in sorted(adj):
        if m not in index:
            visit(m)
    return out


def test_no_import_cycles():
    assert _import_cycles() == []


LAZY_PACKAGES = ["mission", "mission.controllers", "mission.engine", "mission.experiment", "mission.orbit", "mission.thermal"]


@pytest.mark.parametrize("name", LAZY_PACKAGES)
def test_the_typed_face_lists_every_lazy_export(name):
    # The names mypy and editors see (the TYPE_CHECKING imports) are the names the package loads on use,
    # and dir() lists them (tab completion).
    import ast
    import importlib

    pkg = importlib.import_module(name)
    assert pkg.__file__ is not None
    tree = ast.parse(Path(pkg.__file__).read_text())
    typed = {
        alias.asname or alias.name
        for node in ast.walk(tree)
        if isinstance(node, ast.If) and getattr(node.test, "id", "") == "TYPE_CHECKING"
        for imp in node.body
        if isinstance(imp, ast.ImportFrom)
        for alias in imp.names
    }
    lazy = next(ast.literal_eval(n.value) for n in tree.body if isinstance(n, ast.Assign) and getattr(n.targets[0], "id", "") in ("_EXPORTS", "_API"))
    assert typed == set(lazy)
    assert set(lazy) <= set(dir(pkg))
    for attr in lazy:
        assert getattr(pkg, attr) is not None


#: The longest a function of mission/ may be (from its ``def`` to its last line, docstring included).
MAX_FUNCTION_LINES = 80
#: The longest a class of mission/engine/ may be: the engine is a thin process layer over small subsystems.
MAX_ENGINE_CLASS_LINES = 150


def _too_long(root: Path) -> list[str]:
    import ast

    out = []
    for path in sorted((root / "mission").rglob("*.py")):
        engine = "engine" in path.relative_to(root / "mission").parts
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if not isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
                continue
            n = (node.end_lineno or node.lineno) - node.lineno + 1
            if not isinstance(node, ast.ClassDef) and n > MAX_FUNCTION_LINES:
                out.append(f"{path.relative_to(root)}:{node.lineno} function {node.name}: {n} lines")
            elif isinstance(node, ast.ClassDef) and engine and n > MAX_ENGINE_CLASS_LINES:
                out.append(f"{path.relative_to(root)}:{node.lineno} class {node.name}: {n} lines")
    return out


def test_no_long_function_in_mission_and_no_long_class_in_the_engine(root):
    # Split a longer one into named helpers (issue 19): short units are what a reader can hold.
    assert _too_long(root) == []


def test_the_length_check_finds_a_long_function(tmp_path):
    # The check itself: a 90-line function in mission/ and a 160-line engine class are both reported.
    (tmp_path / "mission" / "engine").mkdir(parents=True)
    body = "\n".join(f"    x{i} = {i}" for i in range(89))
    (tmp_path / "mission" / "long.py").write_text(f"def f():\n{body}\n")
    methods = "\n".join(f"    def m{i}(self):\n        return {i}\n" for i in range(60))
    (tmp_path / "mission" / "engine" / "big.py").write_text(f"class Big:\n{methods}")
    (tmp_path / "mission" / "big_elsewhere.py").write_text(f"class Big:\n{methods}")
    assert [line.split(": ")[0] for line in _too_long(tmp_path)] == ["mission/engine/big.py:1 class Big", "mission/long.py:1 function f"]
