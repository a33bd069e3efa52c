"""Sweeps: the same tables in-process, on a local pool and on a Dask cluster; kill and resume; lost workers; validation."""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
import pytest

from mission.engine import run_mission
from mission.errors import ScenarioError
from mission.metrics import modified_auc
from mission.scenario import load_scenario, scenario_from_dict
from mission.sweep import run_sweep
from mission.sweep.stats import bootstrap_ratio
from mission.sweep.tasks import CRASH_ENV, derive_seed, plan, segment_scenario, segments

ROOT = Path(__file__).resolve().parents[2]
SMOKE = ROOT / "scenarios" / "smoke.yaml"
TABLES = ("tasks.csv", "summary.csv", "comparison.csv", "recalibrations.csv")
# A grid where the second value knocks the fibre often enough for recalibrations within half an orbit.
GRID = """
sweep:
  grid:
    - path: disturbances.events[0].rate_per_day
      values: [4, 60]
"""
OPTS: dict[str, Any] = dict(controllers=["ha", "oracle"], seeds=3, orbits=1.5, chunk_orbits=0.5)
CLI_OPTS = ["--controllers", "ha,oracle", "--seeds", "3", "--orbits", "1.5", "--chunk-orbits", "0.5", "--quiet"]
N_TASKS = 2 * 3 * 3 * 2  # variants x seeds x segments x controllers
N_ROWS = N_TASKS


@pytest.fixture(scope="module")
def grid_file(tmp_path_factory):
    path = tmp_path_factory.mktemp("scen") / "grid.yaml"
    path.write_text(SMOKE.read_text() + GRID)
    return path


@pytest.fixture(scope="module")
def scenario(grid_file):
    return load_scenario(grid_file)


@pytest.fixture(scope="module")
def reference(scenario, tmp_path_factory):
    """The sweep run in this process, one task after another."""
    out = tmp_path_factory.mktemp("ref") / "run"
    info = run_sweep(scenario, base_seed=scenario.seed, out=out, workers=0, quiet=True, **OPTS)
    assert info["ran"] == N_TASKS
    return out


def _same_tables(a: Path, b: Path) -> None:
    for name in TABLES:
        assert (a / name).read_bytes() == (b / name).read_bytes(), f"{name} differs between {a} and {b}"
    pd.testing.assert_frame_equal(pd.read_csv(a / "tasks.csv"), pd.read_csv(b / "tasks.csv"), check_exact=True)


def _cli(*args, env=None, **kw):
    return subprocess.run([sys.executable, "-m", "mission.run", *args], cwd=ROOT, capture_output=True, text=True, timeout=240, env=env, **kw)


# --- one table wherever the tasks run ---------------------------------------------------------


def test_reference_tables_are_whole_and_sorted(reference):
    tasks = pd.read_csv(reference / "tasks.csv")
    assert len(tasks) == N_ROWS and not tasks.duplicated(["task", "controller"]).any()
    assert list(tasks.columns[:8]) == [
        "scenario",
        "task",
        "variant",
        "disturbances.events[0].rate_per_day",
        "controller",
        "seed_index",
        "segment",
        "start_orbit",
    ]
    order = tasks.assign(c=tasks.controller.map({"ha": 0, "oracle": 1}))[["variant", "c", "seed_index", "segment"]]
    assert order.equals(order.sort_values(list(order.columns)))
    assert sorted(set(tasks["disturbances.events[0].rate_per_day"])) == [4.0, 60.0]
    assert tasks.groupby(["variant", "controller", "seed_index"]).orbits.sum().eq(1.5).all()
    summary = pd.read_csv(reference / "summary.csv")
    assert len(summary) == 2 * 2 * 3 and (summary.segments == 3).all()
    comp = pd.read_csv(reference / "comparison.csv")
    assert len(comp) == 4 and (comp.seeds == 3).all() and (comp.segments == 9).all()
    recal = pd.read_csv(reference / "recalibrations.csv")
    assert len(recal) > 0 and set(recal.task) <= set(tasks.task)
    page = (reference / "report.html").read_text()
    assert page.count("data:image/png;base64,") >= 2 and "Comparison" in page and "roc.png" in page
    assert (reference / "metrics_vs_disturbances_events_0_rate_per_day.png").stat().st_size > 10_000
    manifest = json.loads((reference / "manifest.json").read_text())
    assert [t["id"] for t in manifest["tasks"]] == list(tasks.task)  # the manifest lists the tasks in table order
    assert manifest["continuous"] is False and "independent segments of 0.5 orbits" in page
    assert len(json.loads((reference / "run_stats.json").read_text())) > 0


def test_every_controller_and_variant_share_the_seed_of_a_segment(reference):
    tasks = pd.read_csv(reference / "tasks.csv")
    seeds = tasks.groupby(["seed_index", "segment"]).seed.nunique()
    assert (seeds == 1).all()  # common random numbers across controllers and variants
    assert tasks.drop_duplicates(["seed_index", "segment"]).seed.is_unique
    assert derive_seed(7, 0, 1) == derive_seed(7, 0, 1) != derive_seed(7, 1, 0) != derive_seed(8, 0, 1)


def test_local_pool_and_dask_cluster_give_the_same_tables_with_a_worker_lost(scenario, reference, tmp_path, monkeypatch):
    distributed = pytest.importorskip("distributed")
    pool = tmp_path / "pool"
    info = run_sweep(scenario, base_seed=scenario.seed, out=pool, workers=2, quiet=True, **OPTS)
    assert info["backend"] == "local process pool" and info["ran"] == N_TASKS
    _same_tables(reference, pool)
    # The cluster's workers inherit the hook: the worker running this task dies on its first attempt.
    victim = "v0001-s0001-g00001-oracle"
    marker = tmp_path / "crashed"
    monkeypatch.setenv(CRASH_ENV, f"{victim}@{marker}")
    with distributed.LocalCluster(n_workers=2, processes=True, threads_per_worker=1, host="127.0.0.1", dashboard_address=None) as cluster:
        dask = tmp_path / "dask"
        info = run_sweep(scenario, base_seed=scenario.seed, out=dask, scheduler=cluster.scheduler_address, quiet=True, **OPTS)
    assert info["backend"] == "Dask cluster" and info["workers"] == 2
    assert marker.exists(), "the hook did not fire: the worker-loss path was not exercised"
    _same_tables(reference, dask)


def test_a_pool_worker_that_dies_mid_task_is_retried(scenario, reference, tmp_path, monkeypatch):
    marker = tmp_path / "crashed"
    monkeypatch.setenv(CRASH_ENV, f"v0000-s0002-g00000-ha@{marker}")
    out = tmp_path / "run"
    info = run_sweep(scenario, base_seed=scenario.seed, out=out, workers=2, quiet=True, **OPTS)
    assert marker.exists() and info["resubmitted"] >= 1
    _same_tables(reference, out)


# --- nothing lost, nothing twice --------------------------------------------------------------


def _stored(folder: Path) -> int:
    """Tasks committed under ``parts/``: their receipts (the commit record, written after the parts)."""
    receipts = folder.parent / "receipts"
    return len([p for p in receipts.glob("*.json") if not p.name.startswith(".")]) if receipts.is_dir() else 0


def test_killed_run_resumes_to_the_same_tables(grid_file, reference, tmp_path):
    out = tmp_path / "run"
    proc = subprocess.Popen(
        [sys.executable, "-m", "mission.run", str(grid_file), *CLI_OPTS, "--workers", "2", "--out", str(out)],
        cwd=ROOT,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        start_new_session=True,
    )
    parts = out / "parts" / "summary"
    deadline = time.time() + 120
    while proc.poll() is None and time.time() < deadline:
        if _stored(parts) >= 4:
            break
        time.sleep(0.005)
    os.killpg(proc.pid, signal.SIGKILL)  # the command and its workers, as a power cut would
    proc.wait(timeout=30)
    done = _stored(parts)
    if done == N_TASKS:
        pytest.skip("the sweep finished before the kill")
    assert 0 < done < N_TASKS and not (out / "tasks.csv").exists()
    res = _cli("--resume", str(out))  # the manifest supplies the scenario and the options
    assert res.returncode == 0, res.stderr
    assert f"{N_TASKS - done} run now, {done} already done" in res.stdout
    _same_tables(reference, out)
    assert not [p for p in parts.iterdir() if p.name.startswith(".")]
    # Resuming a finished sweep runs nothing and rewrites the same bytes.
    res = _cli(str(grid_file), *CLI_OPTS, "--resume", str(out))
    assert res.returncode == 0 and "(0 run now" in res.stdout
    _same_tables(reference, out)


def test_resume_refuses_a_different_sweep(grid_file, reference):
    res = _cli(str(grid_file), *CLI_OPTS[:2], "--seeds", "2", *CLI_OPTS[4:], "--resume", str(reference))
    assert res.returncode == 2 and "Traceback" not in res.stderr
    line = res.stderr.strip().splitlines()[-1]
    assert "differs from the one there (seeds: 3 there, 2 here)" in line
    res = _cli(str(grid_file), *CLI_OPTS, "--workers", "0", "--out", str(reference))
    assert res.returncode == 2 and "already holds a sweep; continue it with --resume" in res.stderr


def test_resume_needs_a_sweep_folder(tmp_path):
    res = _cli("--resume", str(tmp_path))
    assert res.returncode == 2 and "no manifest.json there" in res.stderr.strip().splitlines()[-1]


# --- tasks are the engine's runs ---------------------------------------------------------------


def test_a_task_is_run_mission_on_its_segment(scenario, reference):
    tasks = pd.read_csv(reference / "tasks.csv")
    p = plan(scenario, OPTS["controllers"], OPTS["seeds"], OPTS["orbits"], OPTS["chunk_orbits"], base_seed=scenario.seed)
    task = next(t for t in p.tasks if t.variant == 1 and t.segment == 2)
    seg = segment_scenario(task.scenario, task.start_orbit)
    assert seg.orbit.start_utc.startswith("2017-05-22T01:34") and seg.disturbances.events[0].rate_per_day == 60
    res = run_mission(seg, "ha", seed=task.seed, orbits=task.orbits)
    row = tasks.set_index(["task", "controller"]).loc[(task.id, "ha")]
    for key in ("recalibrations", "uptime", "alignment_energy_Wh", "heater_energy_Wh", "vibration_events"):
        assert row[key] == res.summary[key]
    assert segments(1.5, 0.5) == [(0.0, 0.5), (0.5, 0.5), (1.0, 0.5)] and segments(1.0, 0.75) == [(0.0, 0.75), (0.0 + 0.75, 0.25)]


def test_a_sweep_is_continuous_by_default_one_task_per_controller(scenario, tmp_path):
    """Without chunk_orbits a task is the whole mission: the state carries on, where segments restart it."""
    out = tmp_path / "continuous"
    opts = dict(controllers=["ha", "oracle"], seeds=2, orbits=1.0)
    info = run_sweep(scenario, base_seed=scenario.seed, out=out, workers=0, quiet=True, chunk_orbits=None, **opts)
    assert info["ran"] == 2 * 2 * 2  # variants x seeds x controllers: the parallelism
    tasks = pd.read_csv(out / "tasks.csv")
    assert (tasks.segment == 0).all() and (tasks.orbits == 1.0).all() and tasks.task.is_unique
    manifest = json.loads((out / "manifest.json").read_text())
    assert manifest["continuous"] is True and manifest["chunk_orbits"] is None
    assert "as one continuous mission each" in (out / "report.html").read_text()
    # A task is run_mission over the whole length, from the scenario's start.
    row = tasks[(tasks.variant == 1) & (tasks.controller == "oracle") & (tasks.seed_index == 1)].iloc[0]
    variant = segment_scenario(plan(scenario, ["oracle"], 2, 1.0, None, scenario.seed).variants[1].plain, 0.0)
    res = run_mission(variant, "oracle", seed=derive_seed(scenario.seed, 1, 0), orbits=1.0)
    for key in ("recalibrations", "uptime", "alignment_energy_Wh", "min_state_of_charge", "vibration_events"):
        assert row[key] == res.summary[key]
    # Cut into segments, the same seed flies a different mission: each segment restarts the battery.
    seg = run_sweep(scenario, base_seed=scenario.seed, out=tmp_path / "seg", workers=0, quiet=True, chunk_orbits=0.5, **opts)
    assert seg["ran"] == 2 * info["ran"]
    chunked = pd.read_csv(tmp_path / "seg" / "tasks.csv")
    first = chunked[(chunked.variant == 1) & (chunked.controller == "oracle") & (chunked.seed_index == 1)]
    assert list(first.start_orbit) == [0.0, 0.5] and first.min_state_of_charge.min() != row.min_state_of_charge


def test_pooled_metrics_agree_with_their_own_records(reference):
    summary = pd.read_csv(reference / "summary.csv")
    recal = pd.read_csv(reference / "recalibrations.csv")
    tasks = pd.read_csv(reference / "tasks.csv")
    for (v, c, s), g in recal.groupby(["variant", "controller", "seed_index"]):
        row = summary[(summary.variant == v) & (summary.controller == c) & (summary.seed_index == s)].iloc[0]
        assert row.alignment_auc == pytest.approx(modified_auc(g.time_to_align_s.to_numpy(float), 3600.0), abs=1e-12)
        assert row.recalibrations == len(g)
    t = tasks[(tasks.variant == 1) & (tasks.controller == "ha")]
    comp = pd.read_csv(reference / "comparison.csv").set_index(["variant", "controller"]).loc[(1, "ha")]
    assert comp.uptime == pytest.approx((t.uptime * t.duration_s).sum() / t.duration_s.sum(), rel=1e-12)
    finite = comp[["alignment_auc", "alignment_auc_lo", "alignment_auc_hi"]].astype(float)
    assert finite.alignment_auc_lo <= finite.alignment_auc <= finite.alignment_auc_hi


# --- confidence intervals ----------------------------------------------------------------------


def test_bootstrap_interval_contains_the_estimate_and_narrows_with_more_seeds():
    rng = np.random.default_rng(5)
    widths = []
    for n in (8, 32, 128):
        up = rng.uniform(0.6, 1.0, n)
        dur = rng.uniform(1.0, 2.0, n)
        est, lo, hi = bootstrap_ratio(up * dur, dur, np.random.default_rng(1))
        assert lo <= est <= hi and est == pytest.approx((up * dur).sum() / dur.sum())
        widths.append(hi - lo)
    assert widths[0] > widths[1] > widths[2]
    assert widths[0] / widths[2] == pytest.approx(4.0, rel=0.35)  # ~ 1/sqrt(n)
    a = bootstrap_ratio([1.0, 2.0, 3.0], [1.0, 1.0, 1.0], np.random.default_rng(3))
    assert a == bootstrap_ratio([1.0, 2.0, 3.0], [1.0, 1.0, 1.0], np.random.default_rng(3))
    est, lo, hi = bootstrap_ratio([0.5], [1.0], np.random.default_rng(0))
    assert est == 0.5 and np.isnan(lo) and np.isnan(hi)


def test_interval_narrows_with_more_seeds_in_a_real_sweep(scenario, reference, tmp_path):
    more = tmp_path / "more"
    run_sweep(scenario, base_seed=scenario.seed, out=more, workers=0, quiet=True, **{**OPTS, "seeds": 12})
    few = pd.read_csv(reference / "comparison.csv").set_index(["variant", "controller"])
    many = pd.read_csv(more / "comparison.csv").set_index(["variant", "controller"])
    w_few = few.loc[(1, "ha"), "uptime_hi"] - few.loc[(1, "ha"), "uptime_lo"]
    w_many = many.loc[(1, "ha"), "uptime_hi"] - many.loc[(1, "ha"), "uptime_lo"]
    assert many.loc[(1, "ha"), "uptime_lo"] <= many.loc[(1, "ha"), "uptime"] <= many.loc[(1, "ha"), "uptime_hi"]
    assert w_many < w_few


# --- the sweep section -------------------------------------------------------------------------


@pytest.mark.parametrize(
    "grid, message",
    [
        (
            [{"path": "power.capacity_wh", "values": [1]}],
            r"sweep\.grid\[0\]\.path='power\.capacity_wh': unknown field 'capacity_wh' in power; did you mean 'capacity_Wh'\?",
        ),
        ([{"path": "powr.capacity_Wh", "values": [1]}], r"unknown field 'powr' in the scenario; did you mean 'power'\?"),
        ([{"path": "power", "values": [1]}], r"sweep\.grid\[0\]\.path='power': names a section, not a field"),
        ([{"path": "stations", "values": [1]}], r"names a list of sections: pick one entry and field, e\.g\. stations\[0\]"),
        ([{"path": "power.capacity_Wh.x", "values": [1]}], r"power\.capacity_Wh is a value, not a section"),
        ([{"path": "power..capacity_Wh", "values": [1]}], r"expected a dotted path of field names"),
        ([{"path": "power[0].capacity_Wh", "values": [1]}], r"power is not a list: drop the \[0\]"),
        ([{"path": "mission.orbits", "values": [1]}], r"mission\.orbits'?: cannot be swept: use --orbits"),
        ([{"path": "seed", "values": [1]}], r"cannot be swept: use --seeds"),
        ([{"path": "power.capacity_Wh", "values": []}], r"sweep\.grid\[0\]\.values=\[\]: give at least one value"),
        ([{"path": "power.capacity_Wh", "values": [1, "big"]}], r"mixes numbers, strings and booleans"),
        ([{"path": "power.capacity_Wh", "values": [1, 1]}], r"sweep\.grid\[0\]\.values\[1\]=1\.0: appears twice"),
        (
            [{"path": "power.capacity_Wh", "values": [1]}, {"path": "power.capacity_Wh", "values": [2]}],
            r"sweep\.grid\[1\]\.path='power\.capacity_Wh': is swept twice",
        ),
        ([{"path": "power.capacity_Wh"}], r"sweep\.grid\[0\]\.values is missing"),
    ],
)
def test_sweep_paths_are_checked_when_the_scenario_loads(grid, message):
    with pytest.raises(ScenarioError, match=message):
        scenario_from_dict({"sweep": {"grid": grid}})


@pytest.mark.parametrize(
    "grid, message",
    [
        ([{"path": "power.capacity_Wh", "values": [100, -5]}], r"^sweep\.grid\[0\]\.values\[1\]=-5\.0: power\.capacity_Wh must be > 0"),
        (
            [{"path": "disturbances.events[7].rate_per_day", "values": [1]}],
            r"sweep\.grid\[0\]\.path='disturbances\.events\[7\]\.rate_per_day': index 7 is out of range: events has 3 entries",
        ),
        (
            [{"path": "schedule.max_window_s", "values": [600, 0.5]}],
            r"^sweep\.grid\[0\]\.values\[1\]=0\.5: schedule\.max_window_s shorter than one controller step",
        ),
        (
            [{"path": "controllers.sac.t_step_s", "values": [31, 5000]}],  # a cross-field check names the variant
            r"^schedule\.max_window_s=1800\.0: shorter than one controller step \(5000 s\).*"
            r"\(in the sweep variant controllers\.sac\.t_step_s=5000\.0\)$",
        ),
    ],
)
def test_every_variant_is_validated_as_a_scenario(grid, message):
    scenario = scenario_from_dict({"sweep": {"grid": grid}})
    with pytest.raises(ScenarioError, match=message):
        plan(scenario, ["ha"], 1, 1.0, 1.0, 1)


def test_bad_sweep_section_is_one_line_on_the_command_line(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text(SMOKE.read_text() + "sweep:\n  grid:\n    - path: power.capacty_Wh\n      values: [1, 2]\n")
    res = _cli(str(bad), "--out", str(tmp_path / "out"))
    assert res.returncode == 2 and "Traceback" not in res.stderr
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and "sweep.grid[0].path='power.capacty_Wh': unknown field 'capacty_Wh'" in lines[0]
    assert not (tmp_path / "out").exists()


def test_a_worker_refuses_a_policy_file_other_than_the_planned_one(tmp_path):
    from mission.errors import ModelFileError
    from mission.sweep.tasks import _check_inputs, input_files

    model = tmp_path / "policy.safetensors"
    model.write_bytes(b"weights v1")
    (tmp_path / "policy.safetensors.json").write_text("{}")
    plain = {"controllers": {"sac": {"model_path": str(model)}}}
    inputs = input_files(plain, ("ha", "sac"))
    assert [name for name, _ in inputs] == [str(model), str(model) + ".json"] and input_files(plain, ("ha",)) == ()
    scenario = load_scenario(SMOKE)
    task = plan(scenario, ["ha"], 1, 1.0, 1.0, 1).tasks[0]
    task = type(task)(**{**task.__dict__, "inputs": inputs})
    _check_inputs(task)  # the same file: fine
    time.sleep(0.01)
    model.write_bytes(b"weights v2")  # retrained between planning and running
    with pytest.raises(ModelFileError, match=r"policy\.safetensors: not the file the sweep was planned with"):
        _check_inputs(task)


# --- damaged parts are run again, never loaded ------------------------------------------------


def test_a_damaged_or_swapped_part_is_detected_and_rerun(scenario, reference, tmp_path):
    import shutil

    from mission.sweep.store import RunStore

    out = tmp_path / "copy"
    shutil.copytree(reference, out)
    summaries = sorted((out / "parts" / "summary").glob("*.parquet"))
    recals = sorted((out / "parts" / "recalibrations").glob("*.parquet"))
    flipped, truncated, swapped_a, swapped_b = summaries[0], summaries[1], summaries[2], summaries[3]
    data = bytearray(flipped.read_bytes())
    data[len(data) // 2] ^= 0x10  # one flipped bit
    flipped.write_bytes(bytes(data))
    truncated.write_bytes(truncated.read_bytes()[:100])  # a disk that filled up mid-write
    shutil.copy(swapped_a, swapped_b)  # another task's part under this task's name
    recals[0].write_bytes(recals[0].read_bytes()[:50])
    damaged = {flipped.stem, truncated.stem, swapped_b.stem, recals[0].stem}
    assert RunStore(out).done() == {p.stem for p in summaries} - damaged
    info = run_sweep(scenario, base_seed=scenario.seed, out=out, workers=0, quiet=True, resume=True, **OPTS)
    assert info["ran"] == len(damaged) and info["already_done"] == N_TASKS - len(damaged)
    _same_tables(reference, out)  # the final tables equal the uninterrupted run's, byte for byte
