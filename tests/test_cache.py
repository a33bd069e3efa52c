"""The disk cache of the tables a run computes the same way every time (mission/cache.py).

What it must keep: a value read back is the computed one to the bit (types too), any change of
an input or of the code is a new entry, a torn entry is recomputed, and it can be turned off.
"""

from __future__ import annotations

import numpy as np
import pytest

from mission import cache
from mission.engine.orbitdata import _propagate, orbit_data
from mission.scenario import load_scenario


@pytest.fixture
def cache_dir(tmp_path, monkeypatch):
    monkeypatch.setenv("MISSION_CACHE_DIR", str(tmp_path / "cache"))
    return tmp_path / "cache"


def _counting(values):
    calls = []

    def compute():
        calls.append(1)
        return {k: np.array(v) for k, v in values.items()}

    return compute, calls


def test_a_stored_entry_is_read_back_to_the_bit_and_not_recomputed(cache_dir):
    x = np.array([0.1, 1 / 3, np.nextafter(1.0, 2.0), -0.0, 5e-324])
    compute, calls = _counting({"x": x, "names": np.array(["eclipse_start", ""])})
    first = cache.cached_arrays("t", "inputs", (__name__,), compute)
    again = cache.cached_arrays("t", "inputs", (__name__,), compute)
    assert calls == [1]
    assert again["x"].tobytes() == x.tobytes() and again["names"].tolist() == ["eclipse_start", ""]
    assert first["x"].tobytes() == again["x"].tobytes()
    assert len(list(cache_dir.glob("t-*.npz"))) == 1


def test_other_inputs_are_another_entry(cache_dir):
    compute, calls = _counting({"x": [1.0]})
    cache.cached_arrays("t", "a", (__name__,), compute)
    cache.cached_arrays("t", "b", (__name__,), compute)
    assert calls == [1, 1] and len(list(cache_dir.glob("t-*.npz"))) == 2


def test_the_code_is_part_of_the_key(cache_dir, monkeypatch):
    compute, calls = _counting({"x": [1.0]})
    cache.cached_arrays("t", "a", (__name__,), compute)
    monkeypatch.setattr(cache, "code_digest", lambda modules: "another version of the code")
    cache.cached_arrays("t", "a", (__name__,), compute)
    assert calls == [1, 1]


def test_a_torn_entry_is_computed_again(cache_dir):
    compute, calls = _counting({"x": [2.0]})
    cache.cached_arrays("t", "a", (__name__,), compute)
    (entry,) = cache_dir.glob("t-*.npz")
    entry.write_bytes(entry.read_bytes()[:20])
    assert cache.cached_arrays("t", "a", (__name__,), compute)["x"].tolist() == [2.0] and calls == [1, 1]


@pytest.mark.parametrize("off", ["off", "0", ""])
def test_it_can_be_turned_off(tmp_path, monkeypatch, off):
    monkeypatch.setenv("MISSION_CACHE_DIR", off)
    monkeypatch.chdir(tmp_path)
    compute, calls = _counting({"x": [1.0]})
    cache.cached_arrays("t", "a", (__name__,), compute)
    cache.cached_arrays("t", "a", (__name__,), compute)
    assert calls == [1, 1] and cache.cache_dir() is None and not list(tmp_path.iterdir())


def test_a_folder_that_cannot_be_written_is_no_error(tmp_path, monkeypatch):
    blocker = tmp_path / "file"
    blocker.write_text("")
    monkeypatch.setenv("MISSION_CACHE_DIR", str(blocker / "cache"))  # a folder under a file
    compute, calls = _counting({"x": [1.0]})
    assert cache.cached_arrays("t", "a", (__name__,), compute)["x"].tolist() == [1.0]


def test_an_orbit_read_from_the_cache_is_the_propagated_one(cache_dir, smoke_path):
    sc = load_scenario(smoke_path)
    duration, step = 3 * 5668.0, sc.mission.step_s
    fresh = _propagate(sc.orbit, sc.stations, duration, step)
    orbit_data(sc.orbit, sc.stations, duration, step)  # computes and stores
    cached = orbit_data(sc.orbit, sc.stations, duration, step)  # reads
    assert list(cache_dir.glob("orbit-*.npz"))
    import dataclasses

    arrays = [f.name for f in dataclasses.fields(fresh) if isinstance(getattr(fresh, f.name), np.ndarray)]
    assert "fixed_position_m" in arrays and len(arrays) >= 9  # every array field, present and future
    for name in arrays:
        assert getattr(cached, name).tobytes() == getattr(fresh, name).tobytes(), name
    # the records keep their Python types (a repr, hence a fingerprint, sees them)
    assert repr(cached.passes) == repr(fresh.passes) and repr(cached.events) == repr(fresh.events)
    assert repr(cached.eclipses) == repr(fresh.eclipses)
    assert (cached.period_s, cached.step_s) == (fresh.period_s, fresh.step_s)
    # another span is another entry
    orbit_data(sc.orbit, sc.stations, duration + step, step)
    assert len(list(cache_dir.glob("orbit-*.npz"))) == 2


def test_the_source_tables_read_from_the_cache_are_the_computed_ones(cache_dir):
    from mission.source import crystal as crystal_module
    from mission.source.config import BenchConfig, SourceConfig
    from mission.source.coupling import AberrationTable, aberration_table
    from mission.source.model import SourceModel

    c = SourceModel.from_config(SourceConfig(), BenchConfig()).crystal
    args = (21.4, 21.4, 1.55, 0.02, 0.01)
    built = AberrationTable.build(*args)
    seen = []
    for _ in range(2):  # computed and stored, then read
        aberration_table.cache_clear()
        crystal_module._brightness_grid.cache_clear()
        crystal_module._focus_table.cache_clear()
        assert aberration_table(*args) == built
        t_grid, b = crystal_module._brightness_grid(c)
        seen.append((b.tobytes(), crystal_module._focus_table(c)[0].c.tobytes()))
    assert seen[0] == seen[1]
    assert seen[1][0] == c.brightness_raw(t_grid).tobytes()
    assert {p.name.split("-")[0] for p in cache_dir.glob("*.npz")} == {"aberration", "brightness", "focus"}


def test_the_orbit_only_outputs_come_back_from_the_cache_byte_for_byte(cache_dir, tmp_path, monkeypatch):
    # The ground track and the CZML depend on the orbit, the stations and the span alone: a second
    # run of the same orbit writes the same bytes (and caption) without drawing; another station
    # list is another entry, drawn again.
    import mission.reporting.mission_page as mp
    from mission.engine.run import orbit_for

    sc = load_scenario("scenarios/smoke.yaml")
    orbit = orbit_for(sc, 2.0)
    assert orbit.source is not None
    duration = 2.0 * orbit.period_s
    first, second, third = (tmp_path / n for n in ("a", "b", "c"))
    for d in (first, second, third):
        d.mkdir()
    made = mp.orbit_outputs(first, sc, orbit, duration)["ground_track"]()
    assert isinstance(made, tuple)
    caption = made[1]
    czml = mp.orbit_outputs(first, sc, orbit, duration)["czml"]()
    drawn: list[int] = []
    real = mp.plot_ground_track

    def counting(*args, **kwargs):
        drawn.append(1)
        return real(*args, **kwargs)

    monkeypatch.setattr(mp, "plot_ground_track", counting)
    assert mp.orbit_outputs(second, sc, orbit, duration)["ground_track"]() == (second / "ground_track.png", caption)
    assert mp.orbit_outputs(second, sc, orbit, duration)["czml"]() == czml
    assert drawn == []
    assert (second / "ground_track.png").read_bytes() == (first / "ground_track.png").read_bytes()
    if czml:
        assert (second / "orbit.czml").read_bytes() == (first / "orbit.czml").read_bytes()
    other = sc.replace(**{"stations": [dict(name="Graz", latitude_deg=47.07, longitude_deg=15.49, altitude_m=400, min_elevation_deg=10)]})
    mp.orbit_outputs(third, other, orbit, duration)["ground_track"]()
    assert drawn == [1]
