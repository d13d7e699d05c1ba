"""Tests of synth.study.pareto: nondominated sets (minimization) and the Pareto plot."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from synth.exceptions import DimensionError
from synth.study.pareto import dominates, nondominated, pareto_plot


def test_dominates_basic():
    assert dominates([1, 1], [2, 2])
    assert dominates([1, 2], [1, 3])
    assert not dominates([1, 2], [1, 2])      # equal: no strict improvement
    assert not dominates([1, 3], [2, 2])      # a trade-off
    assert not dominates([np.nan, 0], [1, 1])  # failed points never dominate
    assert not dominates([1.0, 1.0], [1.0, 1.005], rtol=0.01)  # within tolerance


def test_nondominated_known_set():
    V = [[1, 5], [2, 3], [3, 3.5], [4, 1], [2, 3], [np.nan, 0.0], [5, 5]]
    mask = nondominated(V)
    assert mask.tolist() == [True, True, False, True, True, False, False]


def test_nondominated_rejects_1d():
    with pytest.raises(DimensionError, match="2-D"):
        nondominated([1.0, 2.0])


@settings(max_examples=60, deadline=None)
@given(st.lists(st.tuples(*(st.integers(0, 6),) * 3), min_size=1, max_size=25))
def test_nondominated_properties(rows):
    V = np.array(rows, float)
    mask = nondominated(V)
    for i in range(len(V)):
        dominated_by = [j for j in range(len(V)) if dominates(V[j], V[i])]
        # a marked point is dominated by none; an unmarked one by at least one marked point
        assert mask[i] == (not dominated_by)
        if not mask[i]:
            assert any(mask[j] for j in dominated_by)


def test_pareto_plot_png_two_and_pairwise():
    V = np.array([[1, 5], [2, 3], [3, 4], [4, 1]], float)
    png = pareto_plot(V, ["a", "b"], labels=["0", "1", "2", "3"], title="t")
    assert png[:8] == b"\x89PNG\r\n\x1a\n"
    V3 = np.column_stack([V, [3, 2, 1, 0]])
    png3 = pareto_plot(V3, ["a", "b", "c"], failed=[False, False, True, False])
    assert png3[:8] == b"\x89PNG\r\n\x1a\n" and len(png3) > len(png)  # three panels
    with pytest.raises(DimensionError, match="at least two objectives"):
        pareto_plot(V[:, :1], ["a"])
    with pytest.raises(DimensionError, match="one entry per objective"):
        pareto_plot(V, ["a"])
