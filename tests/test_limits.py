"""Tests of synth.limits (Tables 5, 6, 7; docs/benchmark.md §4, §5)."""

from __future__ import annotations

import pytest

from synth.exceptions import ParameterError
from synth.benchmark.limits import ACTUATOR, SUSPENSION_LIMITS, TIRE, deflection_limits, effective_limits
from synth.benchmark.params import TruckParameters
from synth.benchmark.truck import static_tire_compression


def test_table5():
    for w in ("front", "rear", "trailer"):
        assert SUSPENSION_LIMITS[f"defl_susp_{w}"] == (-0.09, 0.14)
    assert SUSPENSION_LIMITS["defl_cabin_front"] == SUSPENSION_LIMITS["defl_cabin_rear"] == (-0.05, 0.05)
    # working space column of Table 5: 0.23 and 0.10 m
    lo, hi = SUSPENSION_LIMITS["defl_susp_rear"]
    assert hi - lo == pytest.approx(0.23)


def test_table6_is_consistent():
    # compression limit = 0.103 - static (paper 5.3, docs/benchmark.md §5), within the printed rounding
    assert TIRE.max_compression == 0.103 and TIRE.force_limit == 0.0
    for key, static in TIRE.static_compression.items():
        assert TIRE.compression[key] == pytest.approx(-(0.103 - static), abs=1e-12)


def test_table7():
    assert ACTUATOR.peak_force == 100e3
    assert ACTUATOR.references["minor"].power_dissipated_kw == 8.98
    assert ACTUATOR.references["pulse"].kind == "peak"


def test_loaded_truck_uses_printed_table6():
    lim = deflection_limits(TruckParameters.loaded())
    assert lim["defl_tire_front"] == (-0.069, 0.034)
    assert lim["defl_tire_rear"] == (-0.079, 0.024)
    assert lim["defl_tire_trailer"] == (-0.083, 0.020)
    assert lim["defl_susp_rear"] == (-0.09, 0.14)


def test_other_loads_use_the_model():
    # paper 5.3, docs/benchmark.md §5: unloaded static compressions 0.0282 / 0.0057 / 0.0029 m from the model
    lim = deflection_limits(TruckParameters.unloaded())
    assert lim["defl_tire_trailer"][1] == pytest.approx(0.0029, abs=5e-5)
    assert lim["defl_tire_rear"] == pytest.approx((-(0.103 - 0.0057), 0.0057), abs=5e-5)
    model = deflection_limits(TruckParameters.loaded(), tire="model")
    assert model["defl_tire_front"][1] == pytest.approx(static_tire_compression(TruckParameters.loaded())[0])
    printed = deflection_limits(TruckParameters.unloaded(), tire="printed")
    assert printed["defl_tire_front"] == (-0.069, 0.034)
    # a perturbed loaded truck is not the benchmark truck any more
    pert = deflection_limits(TruckParameters.loaded().perturbed(M_t=1.05))
    assert pert["defl_tire_trailer"][1] > 0.0204


def test_effective_limits():
    lim = {"defl_tire_front": (-0.069, 0.034), "defl_susp_rear": (-0.09, 0.14)}
    eff = effective_limits(lim, {"defl_tire_front": (-0.06907, 0.01)})
    assert eff["defl_tire_front"] == (-0.06907, 0.034)  # docs/benchmark.md §4 example
    assert eff["defl_susp_rear"] == (-0.09, 0.14)
    with pytest.raises(ParameterError, match="finite"):
        effective_limits(lim, {"defl_susp_rear": (float("nan"), 0.0)})


def test_bad_tire_source():
    with pytest.raises(ParameterError, match="tire must be"):
        deflection_limits(TruckParameters.loaded(), tire="table")  # type: ignore[arg-type]
