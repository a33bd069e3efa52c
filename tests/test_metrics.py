"""The modified ROC-AUC (paper, Results Eq. 1 and Supplementary Note 3)."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from mission.metrics import accuracy_curve, modified_auc

T = 3600.0


def test_limits_stated_in_the_paper():
    # "normalized such that AUC = 1.0 when all trials converge at t=0, and AUC approaches 0 for no convergence".
    assert modified_auc([0.0, 0.0, 0.0], T) == 1.0
    assert modified_auc([np.nan, np.nan], T) == 0.0
    assert modified_auc([T / 2], T) == pytest.approx(0.5)
    assert modified_auc([7200.0], T) == 0.0  # aligned only after the horizon counts as not aligned


@settings(max_examples=100, deadline=None)
@given(st.lists(st.one_of(st.floats(0, 5000), st.just(float("nan"))), min_size=1, max_size=40))
def test_closed_form_equals_the_integral_of_the_accuracy_curve(times):
    # Independent check: integrate A(t) numerically on a fine grid (trapezoid, 1 s spacing at most 1/3600 error per step).
    grid = np.linspace(0, T, 36001)
    a = accuracy_curve(times, grid)
    numeric = np.trapezoid(a, grid) / T
    assert modified_auc(times, T) == pytest.approx(numeric, abs=2 / 3600 + 1e-9)


def test_accuracy_curve_counts_trials_aligned_before_t():
    a = accuracy_curve([60.0, 120.0, np.nan, 600.0], [0, 60, 61, 599, 601, 3600])
    assert list(a) == [0.0, 0.0, 0.25, 0.5, 0.75, 0.75]


def test_median_is_infinite_when_most_attempts_fail():
    # Unaligned attempts count as never (A(t) never reaches 1/2): the median is +inf, not NaN and not the
    # median of the aligned few (issue 11: auc.csv showed NaN).
    from mission.metrics import alignment_stats, time_quantile

    times = [10.0, 20.0, np.nan, np.nan, np.nan]
    stats = alignment_stats(times, T)
    assert stats["median_time_to_align_s"] == np.inf and stats["p90_time_to_align_s"] == np.inf
    assert stats["aligned_fraction"] == pytest.approx(0.4)
    assert time_quantile(times, 0.4, T) == 20.0  # A(20 s) = 2/5 reaches 0.4 exactly
    assert time_quantile([5.0, 7200.0], 0.5, T) == 5.0 and time_quantile([7200.0, 7300.0], 0.5, T) == np.inf


@settings(max_examples=100, deadline=None)
@given(st.lists(st.one_of(st.floats(0, 5000), st.just(float("nan"))), min_size=1, max_size=40), st.floats(0.05, 1.0))
def test_quantile_is_where_the_accuracy_curve_reaches_q(times, q):
    # The q-quantile t_q is the first time with A(t) >= q: just before it A < q, at it (inclusive) A >= q.
    from mission.metrics import time_quantile

    tq = time_quantile(times, q, T)
    t = np.asarray(times, dtype=float)
    share_by = lambda x: float(np.mean(np.where(np.isfinite(t), t, np.inf) <= x))  # noqa: E731
    if np.isfinite(tq):
        assert share_by(tq) >= q - 1e-12
        assert share_by(np.nextafter(tq, -np.inf)) < q
    else:
        assert share_by(T) < q
