"""The layering a reader relies on, checked as a user would meet it (issue 8)."""

from __future__ import annotations

import subprocess
import sys

import pytest


def _python(code: str, cwd=None) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120, cwd=cwd)


def test_the_scenario_type_is_cheap():
    # Config depends on nothing above it: reading a scenario loads no simulation framework or RL stack.
    proc = _python("import sys, mission.scenario as s; s.load_scenario('scenarios/leo.yaml'); "
                   "print(sorted(m for m in ('simpy', 'gymnasium', 'torch', 'stable_baselines3', 'pandas', 'scipy', "
                   "'matplotlib') if m in sys.modules))")
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip() == "[]"


def test_running_the_shipped_policy_needs_no_rl_stack(tmp_path):
    # From another folder (as after a wheel install): the default policy resolves to the package's copy,
    # and loading and running it imports neither torch, gymnasium nor stable-baselines3.
    code = ("import sys, numpy as np; from mission.controllers.config import SACConfig; "
            "from mission.controllers.sac import SACController; c = SACController.from_config(SACConfig()); "
            "a = c.policy.act(np.zeros(20)); assert a.shape == (3,) and np.all(np.abs(a) <= 1); "
            "print(sorted(m for m in ('torch', 'gymnasium', 'stable_baselines3') if m in sys.modules))")
    proc = _python(code, cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip() == "[]"


@pytest.mark.parametrize("code", [
    "import gymnasium as gym, mission; env = gym.make('mission/FiberAlign-v0')",
    "import gymnasium as gym; env = gym.make('mission:mission/FiberAlign-v0')",
    "import mission.rl, gymnasium as gym; env = gym.make('mission/FiberAlign-v0')",
])
def test_the_environment_is_registered_in_a_fresh_interpreter(code, tmp_path):
    pytest.importorskip("gymnasium")
    # Its default scenario is the embedded one, not a path relative to the working folder.
    proc = _python(code + "; obs, _ = env.reset(seed=1); assert obs.shape == (20,)", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr


def test_import_linter_contracts_hold(root):
    # The contracts in pyproject.toml (physics pure, configs at the bottom, layers); CI runs lint-imports too.
    lint = pytest.importorskip("importlinter")
    del lint
    proc = subprocess.run([sys.executable, "-m", "importlinter.cli", "--no-cache"], capture_output=True, text=True,
                          timeout=300, cwd=root)
    if "No module named importlinter.cli" in proc.stderr:
        proc = subprocess.run(["lint-imports", "--no-cache"], capture_output=True, text=True, timeout=300, cwd=root)
    assert proc.returncode == 0, proc.stdout[-3000:]
    assert "BROKEN" not in proc.stdout
