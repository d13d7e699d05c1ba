"""Tests of synth.comfort (Table 4 weights, Table 3 boundaries, ISO 2631-1 W_k)."""

from __future__ import annotations

import numpy as np
import pytest

from synth.benchmark.comfort import (
    ISO2631_BOUNDARIES,
    fatigue_boundary,
    horizontal_weight,
    sensitivity_asymptote,
    vertical_weight,
    wk_weight,
)
from synth.exceptions import ParameterError


def mag(sys, f_hz):
    f = np.atleast_1d(np.asarray(f_hz, dtype=float))
    return np.abs(np.asarray(sys(2j * np.pi * f)).reshape(-1))


def test_table4_corner_points():
    # Table 4 asymptotes: vertical 0.4 (0.5-2 Hz), 1.0 (5-16 Hz), 0.16 at 100 Hz
    assert sensitivity_asymptote([0.5, 2, 5, 16, 100]) == pytest.approx([0.4, 0.4, 1.0, 1.0, 0.16])
    assert sensitivity_asymptote([0.5, 2, 100], "horizontal") == pytest.approx([1.0, 1.0, 0.02])
    # slopes: ∝ f between 2 and 5 Hz, ∝ 1/f above 16 Hz
    assert sensitivity_asymptote(3.0) == pytest.approx(0.4 * 3 / 2)
    assert sensitivity_asymptote(50.0) == pytest.approx(16 / 50)


@pytest.mark.parametrize("axis,weight", [("vertical", vertical_weight), ("horizontal", horizontal_weight)])
def test_weights_follow_the_asymptotes(axis, weight):
    W = weight()
    f = np.geomspace(0.5, 100, 500)
    ratio = mag(W, f) / sensitivity_asymptote(f, axis)
    # a real filter departs from its asymptotes by ~3 dB at the corners (-3 dB of a single corner
    # plus the tails of its neighbours: 3.27 dB at 0.5 Hz, 3.34 dB at 16 Hz)
    db = np.abs(20 * np.log10(ratio))
    assert np.all(db < 3.4)
    assert np.max(db) > 2.9  # the corners are where they should be (an asymptote-free filter fails)
    # far from corners it is on the asymptote; 100 Hz within 2 %
    assert mag(W, 100.0)[0] == pytest.approx(sensitivity_asymptote(100.0, axis), rel=0.02)
    assert mag(W, 0.05)[0] < 0.011 * sensitivity_asymptote(0.5, axis)  # 2nd-order high-pass: (0.05/0.5)^2
    assert np.all(W.poles().real < 0)


def test_vertical_weight_exact_form():
    # docs/benchmark.md §7: 0.4 (1+s/(2π2)) / ((1+s/(2π5))(1+s/(2π16))) × Butterworth HP at 0.5 Hz
    f = 8.0
    s = 2j * np.pi * f
    w0 = 2 * np.pi * 0.5
    expected = 0.4 * (1 + s / (2 * np.pi * 2)) / ((1 + s / (2 * np.pi * 5)) * (1 + s / (2 * np.pi * 16))) \
        * s**2 / (s**2 + np.sqrt(2) * w0 * s + w0**2)
    assert complex(np.asarray(vertical_weight()(s)).reshape(-1)[0]) == pytest.approx(expected)
    assert mag(vertical_weight(), 0.5)[0] == pytest.approx(0.4 * abs(1 + 0.25j) / np.sqrt(2) /
                                                           (abs(1 + 0.1j) * abs(1 + 0.5j / 16)), rel=1e-9)


def test_wk_matches_iso2631_table():
    # ISO 2631-1:1997 Table 3, W_k factors (x1000): 1 Hz 482, 2 Hz 531, 5 Hz 1039, 8 Hz 1036, 16 Hz 768, 40 Hz 314
    W = wk_weight()
    ref = {1.0: 0.482, 2.0: 0.531, 5.0: 1.039, 8.0: 1.036, 16.0: 0.768, 40.0: 0.314}
    for f, value in ref.items():
        assert mag(W, f)[0] == pytest.approx(value, rel=0.02), f
    assert W.nstates == 8


def test_table3_boundaries():
    # Table 3 / paper 5.2, docs/benchmark.md §5
    assert ISO2631_BOUNDARIES["vertical"][8][0] == (1.0, 0.63)
    assert fatigue_boundary([1, 4, 8, 80]) == pytest.approx([0.63, 0.315, 0.315, 3.15])
    assert fatigue_boundary([1, 4, 8, 80], hours=1) == pytest.approx([2.36, 1.18, 1.18, 11.8])
    assert fatigue_boundary([1, 2, 80], axis="horizontal") == pytest.approx([0.224, 0.224, 9.0])
    assert fatigue_boundary(80, hours=1, axis="horizontal") == pytest.approx(33.5)
    # ISO shape: ∝ f^-1/2 from 1 to 4 Hz, ∝ f from 8 to 80 Hz
    assert fatigue_boundary(2.0) == pytest.approx(0.63 / np.sqrt(2))
    assert fatigue_boundary(16.0) == pytest.approx(0.63)
    # exposure = 2x, reduced comfort = /3.15
    assert fatigue_boundary(5.0, kind="exposure") == pytest.approx(0.63)
    assert fatigue_boundary(5.0, kind="comfort") == pytest.approx(0.1)
    # constant below 1 Hz down to 0.5 Hz
    assert fatigue_boundary(0.5) == pytest.approx(0.63)


@pytest.mark.parametrize("kwargs,match", [
    ({"f_hz": 0.3}, "f_hz must be within"), ({"f_hz": 90.0}, "f_hz must be within"),
    ({"f_hz": 5.0, "hours": 4}, "hours must be one of"), ({"f_hz": 5.0, "axis": "lateral"}, "axis"),
    ({"f_hz": 5.0, "kind": "pain"}, "kind must be one of"),
])
def test_boundary_bad_input(kwargs, match):
    with pytest.raises(ParameterError, match=match):
        fatigue_boundary(**kwargs)


def test_asymptote_bad_input():
    with pytest.raises(ParameterError, match="Table 4 range"):
        sensitivity_asymptote(200.0)
