"""Report numbers: units, sensible precision, never ``1.5e+04``."""

import math
from datetime import datetime, timezone

import numpy as np
import pandas as pd
import pytest
from hypothesis import given
from hypothesis import strategies as st

from mission.reporting import fmt

NB = fmt.NBSP


@pytest.mark.parametrize(
    "value, text",
    [
        (4.782e8, f"4.78{NB}×{NB}10⁸"),  # the count
        (9.996e5, f"1.00{NB}×{NB}10⁶"),  # rounding carries into the exponent
        (2.5e-5, f"2.50{NB}×{NB}10⁻⁵"),
        (1234.6, "1235"),  # positional below 10^4, 3 significant figures at least
        (0.9238, "0.924"),
        (-0.02786, "−0.0279"),
        (0.0, "0"),
        (float("inf"), "∞"),
        (float("nan"), "—"),
    ],
)
def test_sig(value, text):
    assert fmt.sig(value) == text


@given(st.floats(allow_nan=False, allow_infinity=False, min_value=-1e30, max_value=1e30))
def test_no_exponent_notation_ever(x):
    for text in (fmt.sig(x), fmt.duration(x), fmt.count(x), fmt.quantity(x, "Wh"), fmt.percent(x)):
        assert "e+" not in text and "e-" not in text and "E" not in text


@pytest.mark.parametrize(
    "seconds, text",
    [
        (1.5e4, f"4.17{NB}h"),  # the "1.5e+04": 15 000 s
        (12.3 * 60, f"12.3{NB}min"),
        (2.471, f"2.47{NB}s"),
        (3 * 86400, f"3.00{NB}d"),
        (float("inf"), "not reached"),
    ],
)
def test_duration_picks_its_unit(seconds, text):
    assert fmt.duration(seconds) == text


def test_counts_and_percentages():
    assert fmt.count(4.782e8, "pairs") == f"4.78{NB}×{NB}10⁸{NB}pairs"
    assert fmt.count(1234) == "1\u2009234"
    assert fmt.percent(0.9418) == f"94.2{NB}%"
    assert fmt.percent(0.99996) == f"99.9{NB}%"  # a shortfall never rounds up to 100 %
    assert fmt.percent(1.0) == f"100{NB}%"


def test_utc_beside_mission_time():
    start = datetime(2017, 5, 22, tzinfo=timezone.utc)
    assert fmt.utc(start, 2 * 86400 + 3661) == "2017-05-24 01:01:01"
    assert fmt.mission_time(2 * 86400 + 3661) == f"T+2{NB}d{NB}01:01:01"
    assert fmt.mission_time(10803.0) == "T+03:00:03"


def test_table_headers_are_words_with_units_in_cells():
    frame = pd.DataFrame(
        {
            "controller": ["ha"],
            "alignment_auc": [0.92377],
            "median_time_to_align_s": [274.4],
            "alignment_energy_Wh": [0.00686],
            "pairs_delivered_in_passes": [7.09e7],
            "max_elevation_deg": [27.48],
        }
    )
    out = fmt.format_table(frame)
    assert list(out.columns) == [
        "controller",
        "modified AUC of alignment times",
        "median time to align",
        "alignment energy",
        "pairs delivered in passes",
        "max elevation",
    ]
    assert out.iloc[0].tolist() == ["ha", "0.924", f"4.57{NB}min", f"6.86{NB}mWh", f"7.09{NB}×{NB}10⁷{NB}pairs", "27.5°"]


def test_format_value_falls_back_without_exponents():
    assert fmt.format_value("unknown_thing", np.float64(1500.0)) == "1500"
    assert fmt.format_value("unknown_thing", 4.782e8) == f"4.782{NB}×{NB}10⁸"
    assert math.isnan(float("nan")) and fmt.format_value("uptime", float("nan")) == "—"
