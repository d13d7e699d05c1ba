"""Tests of synth.params (Table 9, docs/benchmark.md §2)."""

from __future__ import annotations

import math

import pytest

from synth.exceptions import ParameterError
from synth.benchmark.params import GRAVITY, LOAD_DEPENDENT, PARAMETER_NAMES, TruckParameters, benchmark_data

# Table 9 symbols (docs/benchmark.md §2), in table order
TABLE9 = (
    "k_tf k_tr k_tt k_sf k_sr k_st k_cf k_cr k_mf k_mr b_sf b_sr b_st b_cf b_cr b_mf b_mr "
    "m_af m_ar m_at M_ch M_t M_cb M_m J_ch J_t J_cb J_m a b c d e f g h i j k l m n o"
).split()


def test_field_names_are_the_table9_symbols():
    assert list(PARAMETER_NAMES) == TABLE9
    assert set(TruckParameters.loaded().as_dict()) == set(TABLE9)


def test_loaded_and_unloaded_values():
    # Table 9 (docs/benchmark.md §2)
    lo, un = TruckParameters.loaded(), TruckParameters.unloaded()
    assert (lo.M_t, lo.J_t) == (30000.0, 300000.0)
    assert (un.M_t, un.J_t) == (1600.0, 16000.0)
    assert (lo.k_tf, lo.k_tr, lo.k_tt) == (2.5e6, 5.0e6, 10.0e6)
    assert (lo.b_sf, lo.b_sr, lo.b_st) == (50e3, 50e3, 100e3)
    assert (lo.a, lo.b, lo.c, lo.d, lo.e, lo.f, lo.g) == (0.9, 2.6, 2.0, 4.7, 7.5, 2.3, 0.1)
    assert set(LOAD_DEPENDENT) == {"M_t", "J_t"}
    # everything else is load independent
    for name in TABLE9:
        if name not in LOAD_DEPENDENT:
            assert getattr(lo, name) == getattr(un, name)


def test_geometry_consistency_of_table9():
    # docs/benchmark.md §2: cabin COM 2.2-0.7 = 0.8+0.7 = 1.5 m, engine COM 1.5-0.7 = 0.3+0.5 = 0.8 m ahead
    p = TruckParameters.loaded()
    assert p.h - p.l == pytest.approx(p.i + p.m) == pytest.approx(1.5)
    assert p.j - p.n == pytest.approx(p.k + p.o) == pytest.approx(0.8)


def test_at_load_is_linear():
    p = TruckParameters.at_load(0.25)
    assert p.M_t == pytest.approx(1600 + 0.25 * (30000 - 1600))
    assert p.J_t == pytest.approx(16000 + 0.25 * (300000 - 16000))
    assert TruckParameters.at_load(1) == TruckParameters.loaded()
    assert TruckParameters.at_load(0.0) == TruckParameters.unloaded()
    assert p.load_fraction() == pytest.approx(0.25)


@pytest.mark.parametrize("bad", [-0.01, 1.3, math.nan, math.inf, "half", None])
def test_load_fraction_outside_range_raises(bad):
    with pytest.raises(ParameterError, match="load fraction"):
        TruckParameters.at_load(bad)


def test_load_fraction_message_names_value():
    with pytest.raises(ParameterError, match=r"\[0, 1\], got 1.3"):
        TruckParameters.at_load(1.3)


def test_perturbed_is_relative_and_replace_absolute():
    p = TruckParameters.loaded()
    q = p.perturbed(M_t=1.1, k_tr=0.9)
    assert q.M_t == pytest.approx(33000.0) and q.k_tr == pytest.approx(4.5e6)
    assert q.M_ch == p.M_ch
    r = p.replace(b_sr=0.0, M_ch=4100.0)
    assert (r.b_sr, r.M_ch) == (0.0, 4100.0)
    assert p.M_ch == 4000.0  # original untouched (frozen)
    with pytest.raises(AttributeError):
        p.M_ch = 1.0  # type: ignore[misc]


def test_unknown_parameter_raises():
    p = TruckParameters.loaded()
    with pytest.raises(ParameterError, match="unknown parameter.*'M_x'"):
        p.perturbed(M_x=1.1)
    with pytest.raises(ParameterError, match="unknown parameter.*'b_tf'"):
        p.replace(b_tf=100.0)  # tire damping does not exist in the model


@pytest.mark.parametrize("name,value", [("M_ch", -4000.0), ("k_tf", 0.0), ("b_sf", 0.0), ("a", -0.9),
                                        ("J_t", math.nan)])
def test_non_positive_values_raise(name, value):
    with pytest.raises(ParameterError, match=name):
        TruckParameters.loaded().replace(**{name: value})


def test_zero_allowed_where_physical():
    # b_sr = 0 is the active plant; f, g are heights that may vanish
    p = TruckParameters.loaded().replace(b_sr=0.0, f=0.0, g=0.0)
    assert p.b_sr == 0.0
    with pytest.raises(ParameterError, match="b_sr must be >= 0, got -1.0"):
        p.replace(b_sr=-1.0)


@pytest.mark.parametrize("factor", [0.0, -1.0, math.inf])
def test_bad_factor_raises(factor):
    with pytest.raises(ParameterError, match="factor for M_t"):
        TruckParameters.loaded().perturbed(M_t=factor)


def test_data_file_carries_provenance():
    data = benchmark_data()
    assert GRAVITY == 9.81
    assert "Table 9" in data["parameters"]["provenance"]
    for section in ("roads", "pulses"):
        assert "Table" in data[section]["provenance"]
