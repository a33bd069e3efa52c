"""An SGP4 failure is one line with skyfield's message once (issue 23: it was the message of every sample)."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from mission.errors import MissionError
from mission.orbit import track as track_module
from mission.scenario import load_scenario


def test_the_propagation_error_quotes_sgp4_once(smoke_path, monkeypatch):
    scenario = load_scenario(smoke_path)
    prop = track_module._Propagator(scenario.orbit, scenario.stations)
    n = 40
    why = "mrt is less than 1.0 which indicates the satellite has decayed"
    # What skyfield returns when SGP4 fails: NaN positions and one message per time sample.
    failed = SimpleNamespace(position=SimpleNamespace(m=np.full((3, n), np.nan)), message=np.array([why] * n, dtype=object))
    monkeypatch.setattr(prop, "satellite", SimpleNamespace(at=lambda t: failed, model=prop.satellite.model))
    with pytest.raises(MissionError) as err:
        prop.track(np.arange(n) * 30.0)
    text = str(err.value)
    assert text.count(why) == 1 and "\n" not in text
    assert text.startswith("SGP4 cannot propagate the orbit at t_s=0 (") and "raise the altitude" in text


def test_sgp4_message_picks_the_failing_samples_message():
    geo = SimpleNamespace(message=np.array([None, None, "decayed", "decayed"], dtype=object))
    assert track_module.sgp4_message(geo, 2) == "decayed"
    assert track_module.sgp4_message(SimpleNamespace(message="one"), 0) == "one"
    assert track_module.sgp4_message(SimpleNamespace(), 0) == "no message"
