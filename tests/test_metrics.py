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
