"""The command-line tools end to end, in a subprocess, as a user runs them."""

import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest

ROOT = Path(__file__).resolve().parents[2]


def _run(*args, cwd=ROOT):
    return subprocess.run([sys.executable, "-m", *args], cwd=cwd, capture_output=True, text=True, timeout=300)


def test_source_characterisation_end_to_end(tmp_path):
    out = tmp_path / "src"
    proc = _run("mission.source", "scenarios/smoke.yaml", "--out", str(out))
    assert proc.returncode == 0, proc.stderr
    table = pd.read_csv(out / "source_vs_temperature.csv")
    assert list(table.columns[:10]) == [
        "temperature_C",
        "delta_k_per_m",
        "signal_nm",
        "idler_nm",
        "opening_angle_deg",
        "spectrum_mean_nm",
        "spectrum_mode_nm",
        "spectrum_std_nm",
        "spectrum_fwhm_nm",
        "brightness_rel",
    ]
    assert len(table) == 201 and table["temperature_C"].iloc[-1] == 100.0
    # Collinear wavelengths exist only above the degeneracy temperature (empty below).
    assert table.loc[table.temperature_C < 25, "signal_nm"].isna().all()
    assert table.loc[table.temperature_C > 26, "signal_nm"].notna().all()
    cmap = pd.read_csv(out / "coupling_map.csv")
    assert list(cmap.columns) == ["r_um", "z_um", "efficiency"]
    assert cmap.r_um.min() == 0 and cmap.r_um.max() == 150 and cmap.z_um.min() == 0 and cmap.z_um.max() == 4000
    for png in ("coupling_map.png", "crystal_wavelengths_angle_dk.png", "crystal_spectrum_brightness.png", "crystal_biphoton.png"):
        assert (out / png).stat().st_size > 10_000
    assert "degeneracy temperature" in proc.stdout and "coupling optimum Z0" in proc.stdout
    assert (out / "scenario.resolved.yaml").is_file() and (out / "provenance.json").is_file()


@pytest.mark.parametrize(
    "yaml_text, fragment",
    [
        ("source:\n  crystal:\n    length_mm: -3\n", "source.crystal.length_mm=-3.0: must be > 0"),
        ("bench:\n  stage:\n    speeed_um_per_s: 5\n", "bench.stage.speeed_um_per_s=5: unknown key; did you mean 'speed_um_per_s'?"),
        ("source: [1, 2\n", "not valid YAML at line"),
    ],
)
def test_bad_input_is_one_line_and_exit_2(tmp_path, yaml_text, fragment):
    bad = tmp_path / "bad.yaml"
    bad.write_text(yaml_text)
    out = tmp_path / "out"
    proc = _run("mission.source", str(bad), "--out", str(out))
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and fragment in lines[0] and "Traceback" not in proc.stderr
    assert not out.exists()  # nothing half-written


def test_missing_scenario_file(tmp_path):
    proc = _run("mission.source", str(tmp_path / "missing.yaml"))
    assert proc.returncode == 2 and "not found" in proc.stderr and "Traceback" not in proc.stderr


def test_benchmark_end_to_end_auc_agrees_with_its_trials(tmp_path):
    import numpy as np

    out = tmp_path / "bench"
    proc = _run("mission.benchmark", "scenarios/smoke.yaml", "--trials", "6", "--controllers", "oracle,ha", "--quiet", "--out", str(out))
    assert proc.returncode == 0, proc.stderr
    trials = pd.read_csv(out / "trials.csv")
    auc = pd.read_csv(out / "auc.csv")
    assert len(trials) == 12 and set(trials.controller) == {"oracle", "ha"}
    for name, g in trials.groupby("controller"):
        t = g.time_to_align_s.to_numpy(dtype=float)
        closed_form = np.mean(np.where(np.isfinite(t), 1 - np.minimum(t, 3600) / 3600, 0.0))  # DESIGN.md, "The metric"
        assert auc.set_index("controller").loc[name, "auc"] == pytest.approx(closed_form, abs=1e-12)
    assert (out / "roc.png").stat().st_size > 10_000


def test_benchmark_unknown_controller(tmp_path):
    proc = _run("mission.benchmark", "scenarios/smoke.yaml", "--controllers", "oracle,magic", "--out", str(tmp_path / "x"))
    assert proc.returncode == 2 and "unknown controller 'magic'; choose from oracle, ha" in proc.stderr and "Traceback" not in proc.stderr


def test_mission_run_end_to_end(tmp_path):
    out = tmp_path / "run"
    proc = _run("mission.run", "scenarios/smoke.yaml", "--orbits", "1.5", "--quiet", "--out", str(out))
    assert proc.returncode == 0, proc.stderr
    summary = pd.read_csv(out / "summary.csv")
    for col in [
        "scenario",
        "controller",
        "orbits",
        "seed",
        "recalibrations",
        "aligned_fraction",
        "alignment_auc",
        "median_time_to_align_s",
        "uptime",
        "pass_uptime",
        "pairs_delivered_in_passes",
        "alignment_energy_Wh",
        "heater_energy_Wh",
        "min_state_of_charge",
    ]:
        assert col in summary.columns
    assert list(summary.controller) == ["ha", "oracle"] and (summary.orbits == 1.5).all()
    assert summary.uptime.between(0, 1).all() and summary.min_state_of_charge.between(0, 1).all()
    recal = pd.read_csv(out / "recalibrations.csv")
    for col in ["controller", "orbit", "start_s", "end_s", "trigger", "aligned", "time_to_align_s", "energy_Wh"]:
        assert col in recal.columns
    tl = pd.read_parquet(out / "timeline.parquet")
    for col in [
        "time_s",
        "sunlit_fraction",
        "in_pass",
        "structure_C",
        "bench_C",
        "oven_C",
        "heater_W",
        "state_of_charge",
        "coupling_efficiency",
        "brightness_rel",
        "pair_rate_rel",
        "mode",
    ]:
        assert col in tl.columns
    page = (out / "report.html").read_text()
    assert page.count("data:image/png;base64,") >= 3 and "<table" in page  # timelines (run, orbit) and ground track
    assert (out / "scenario.resolved.yaml").is_file() and "mission.run" in (out / "provenance.json").read_text()
    assert "uptime" in proc.stdout and "report:" in proc.stdout


@pytest.mark.parametrize(
    "yaml_text, fragment",
    [
        ("orbit:\n  altitude_km: -500\n  inclination_deg: 97\n", "orbit.altitude_km=-500.0"),
        ("stations:\n  - name: nowhere\n    latitude_deg: 120\n    longitude_deg: 0\n", "stations[0].latitude_deg=120.0"),
        ("schedule:\n  max_window_s: 5\n", "schedule.max_window_s=5.0: shorter than one controller step"),
    ],
)
def test_mission_bad_input_is_one_line(tmp_path, yaml_text, fragment):
    bad = tmp_path / "bad.yaml"
    bad.write_text(yaml_text)
    proc = _run("mission.run", str(bad), "--out", str(tmp_path / "out"))
    assert proc.returncode == 2 and "Traceback" not in proc.stderr
    assert fragment in proc.stderr.strip().splitlines()[-1]
    assert not (tmp_path / "out" / "summary.csv").exists()


def test_ctrl_c_keeps_what_was_finished(tmp_path):
    import signal
    import time

    out = tmp_path / "run"
    proc = subprocess.Popen(
        [sys.executable, "-m", "mission.run", "scenarios/smoke.yaml", "--orbits", "40", "--controllers", "oracle,ha", "--quiet", "--out", str(out)],
        cwd=ROOT,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    deadline = time.time() + 240
    while not (out / "summary.csv").exists() and proc.poll() is None and time.time() < deadline:
        time.sleep(0.05)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=120)
    if proc.returncode == 0:
        pytest.skip("the run finished before the interrupt arrived")
    assert proc.returncode == 130 and "Traceback" not in err
    summary = pd.read_csv(out / "summary.csv")
    # The controllers that finished are kept whole, in the scenario's order (with two cores both fly at once, so
    # either may finish first: mission.engine.job flies them in forked workers).
    kept = list(summary.controller)
    assert kept and kept == [c for c in ("oracle", "ha") if c in kept] and (summary.orbits == 40).all()
    from mission.files import OUTPUTS_LOG
    from mission.reporting.outdir import LOCK, MARKER

    # no half-written temporary file (the claim's marker and lock and the outputs log are the only dotfiles)
    assert not [p for p in out.iterdir() if p.name.startswith(".") and p.name not in (MARKER, LOCK, OUTPUTS_LOG)]
