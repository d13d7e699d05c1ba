"""Tests of synth.quantize (12-bit measurement model, docs/benchmark.md §3)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from synth.exceptions import ParameterError, SignalError
from synth.realize.quantize import (
    Quantizer,
    measurement_noise_intensities,
    measurement_quantizers,
    noise_intensity,
)


def test_lsb_and_levels_mid_tread():
    q = Quantizer(12, -0.15, 0.15)
    # 12 bits over 0.3 m: 4096 codes, LSB = 0.3/4096 = 73.2 µm
    assert q.n_levels == 4096
    assert q.lsb == pytest.approx(0.3 / 4096, rel=1e-15)
    # mid-tread: zero is a level, the end levels are -R and R - lsb
    assert q(0.0) == 0.0
    assert q(-1.0) == pytest.approx(-0.15)
    assert q(1.0) == pytest.approx(0.15 - q.lsb)
    assert q.noise_variance == pytest.approx(q.lsb**2 / 12)


@settings(max_examples=200, deadline=None)
@given(st.floats(-0.15 - 0.15 / 4096 * 0.999, 0.15 - 0.15 / 4096 * 1.001))
def test_error_within_half_lsb_inside_range(x):
    q = Quantizer(12, -0.15, 0.15)
    assert abs(float(q(x)) - x) <= q.lsb / 2 * (1 + 1e-9)


def test_values_are_levels_and_monotone():
    q = Quantizer(8, -2.0, 3.0)
    x = np.linspace(-4, 5, 5001)
    y = q(x)
    assert np.all(np.diff(y) >= 0)
    k = (y - q.lo) / q.lsb
    np.testing.assert_allclose(k, np.round(k), atol=1e-9)
    assert np.unique(y).size == q.n_levels


def test_clipping_reported():
    q = Quantizer(12, -250.0, 250.0)
    rng = np.random.default_rng(0)
    x = rng.normal(0, 150, 10_000)
    rep = q.report(x)
    expected_low = int(np.sum(x < -250 - q.lsb / 2))
    expected_high = int(np.sum(x >= 250 - q.lsb / 2))
    assert rep.n_clipped_low == expected_low > 0
    assert rep.n_clipped_high == expected_high > 0
    assert rep.n_clipped == expected_low + expected_high
    assert rep.clip_fraction == pytest.approx(rep.n_clipped / 10_000)
    assert rep.max_abs_error_in_range <= q.lsb / 2 * (1 + 1e-12)
    # clipped samples sit on the end levels
    assert np.all(rep.values[x < -250] == -250.0)
    assert np.all(rep.values[x > 250] == pytest.approx(250 - q.lsb))
    assert q.report(np.zeros(5)).n_clipped == 0


def test_uniform_error_variance_matches_lsb2_over_12():
    # a busy signal spanning many LSBs: the rounding error is ~uniform, variance LSB²/12
    q = Quantizer(12, -1.0, 1.0)
    x = np.random.default_rng(1).uniform(-0.9, 0.9, 200_000)
    e = q(x) - x
    assert np.var(e) == pytest.approx(q.noise_variance, rel=0.02)


def test_encode_decode_roundtrip_and_bad_codes():
    q = Quantizer(4, 0.0, 1.6)
    codes = np.arange(16)
    np.testing.assert_array_equal(q.encode(q.decode(codes)), codes)
    with pytest.raises(ParameterError, match="codes must be in"):
        q.decode([16])
    with pytest.raises(ParameterError, match="NaN"):
        q.encode([np.nan])


@pytest.mark.parametrize(
    "kwargs, msg",
    [
        (dict(bits=0, lo=-1, hi=1), "bits must be in"),
        (dict(bits=2.5, lo=-1, hi=1), "bits must be an integer"),
        (dict(bits=12, lo=1, hi=1), "lo < hi"),
        (dict(bits=12, lo=0, hi=np.inf), "lo < hi"),
    ],
)
def test_bad_quantizer(kwargs, msg):
    with pytest.raises(ParameterError, match=msg):
        Quantizer(**kwargs)


def test_measurement_quantizers_defaults_and_overrides():
    qs = measurement_quantizers()
    assert list(qs) == ["y_defl_front", "y_defl_rear", "y_acc_front", "y_acc_rear"]
    assert (qs["y_defl_rear"].lo, qs["y_defl_rear"].hi) == (-0.15, 0.15)
    assert (qs["y_acc_front"].lo, qs["y_acc_front"].hi) == (-250.0, 250.0)
    qs2 = measurement_quantizers({"y_acc_rear": 100.0, "y_defl_front": (-0.09, 0.14)})
    assert (qs2["y_acc_rear"].lo, qs2["y_acc_rear"].hi) == (-100.0, 100.0)
    assert (qs2["y_defl_front"].lo, qs2["y_defl_front"].hi) == (-0.09, 0.14)
    with pytest.raises(SignalError, match="y_bogus"):
        measurement_quantizers({"y_bogus": 1.0})
    with pytest.raises(ParameterError, match="half-range"):
        measurement_quantizers({"y_acc_rear": -1.0})


def test_noise_intensity_variance_at_nyquist():
    q = Quantizer(12, -0.15, 0.15)
    N = noise_intensity(q, 0.002)
    assert N == pytest.approx(q.lsb**2 / 12 * 0.002)
    # white noise of two-sided intensity N band-limited to |ω| <= π/Ts has variance N/Ts
    assert N / 0.002 == pytest.approx(q.noise_variance)
    d = measurement_noise_intensities()
    assert d["y_acc_rear"] / d["y_defl_rear"] == pytest.approx((500 / 0.3) ** 2)
    with pytest.raises(ParameterError, match="Ts_min"):
        noise_intensity(q, 0.0)
