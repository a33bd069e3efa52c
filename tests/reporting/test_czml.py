"""The CZML export: the orbit where SGP4 puts it, the run's eclipses and passes on its UTC clock."""

import json
import sys

import numpy as np
import pytest

from mission.constants import EARTH_RADIUS_M
from mission.engine.run import orbit_for
from mission.errors import MissionError
from mission.reporting.czml import write_czml
from mission.scenario import load_scenario

from .conftest import SMOKE


@pytest.fixture(scope="module")
def flown():
    scenario = load_scenario(SMOKE)
    orbit = orbit_for(scenario, 2.0)
    return scenario, orbit, 2.0 * orbit.period_s


def test_without_czml3_the_export_says_how_to_get_it(flown, tmp_path, monkeypatch):
    monkeypatch.setitem(sys.modules, "czml3", None)  # import czml3 -> ImportError
    with pytest.raises(MissionError, match=r"pip install 'mission\[czml\]'"):
        write_czml(tmp_path / "orbit.czml", *flown)


def test_czml_holds_the_orbit_eclipses_and_passes(flown, tmp_path):
    pytest.importorskip("czml3", reason="czml3 is not installed (the optional 'czml' extra)")
    scenario, orbit, duration = flown
    doc = json.loads(write_czml(tmp_path / "orbit.czml", scenario, orbit, duration).read_text())
    packets = {p["id"]: p for p in doc}
    assert doc[0]["id"] == "document"
    # The Micius default run starts 2017-05-22T00:00:00Z and lasts two ~94.5 min orbits.
    assert packets["document"]["clock"]["interval"] == "2017-05-22T00:00:00Z/2017-05-22T03:08:57Z"
    pos = packets["satellite"]["position"]
    assert pos["referenceFrame"] == "FIXED"
    xyz = np.asarray(pos["cartesian"], float).reshape(-1, 4)[:, 1:]
    altitude_km = (np.linalg.norm(xyz, axis=1) - EARTH_RADIUS_M) / 1e3
    assert 470 < altitude_km.min() and altitude_km.max() < 540  # Micius: ~500 km, e = 0.0014 (its TLE)
    eclipses = packets["eclipse"]["availability"]
    assert len(eclipses) == len(orbit.eclipses) == 2
    passes = [p for k, p in packets.items() if k.startswith("pass-")]
    assert len(passes) == len([p for p in orbit.passes if p.start_s < duration]) == 1
    assert passes[0]["polyline"]["positions"]["references"][1] == "satellite#position"
    assert passes[0]["availability"].startswith("2017-05-22T03:00")
