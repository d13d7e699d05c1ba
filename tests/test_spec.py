"""Tests of synth.benchmark.spec: the realization and actuator numbers come from the data file.

Known answers: eq. 4 of the paper (docs/benchmark.md §5, "Realization"): ``Ts >= 0.002 + 0.00004 n_c²``,
``Ts <= 0.01`` s, which "limits n_c to 14"; 12-bit measurements; Table 7's peak force 100 kN.
"""

from __future__ import annotations

import shutil
from importlib import resources

import pytest

from synth.benchmark.config import NoiseConfig, ReductionConfig, WeightsConfig
from synth.benchmark.spec import SampleTimeRule, benchmark_spec, load_spec, measurement_quantizers
from synth.exceptions import ParameterError, SignalError
from synth.realize import quantize


def _packaged_yaml():
    return resources.files("synth.benchmark").joinpath("data", "benchmark.yaml")


def test_packaged_numbers_are_the_papers():
    s = benchmark_spec()
    # eq. 4 as printed (reconstructed) and the "n_c limited to 14" sentence of the paper
    assert (s.sample_time.ts_base, s.sample_time.ts_per_order2, s.sample_time.ts_max) == (0.002, 0.00004, 0.01)
    assert s.sample_time.nc_max == 14
    assert s.sample_time.min_sample_time(14) == pytest.approx(0.00984, rel=1e-12)
    assert s.sample_time.min_sample_time(15) > s.sample_time.ts_max
    assert s.adc_bits == 12
    assert s.peak_force.value == 100e3 and s.peak_force.unit == "N"
    assert "Table 7" in s.peak_force.provenance
    assert s.measurement_names == ("y_defl_front", "y_defl_rear", "y_acc_front", "y_acc_rear")
    assert s.measurement_range("y_acc_rear").half_range == 250.0
    assert "design choice" in s.measurement_range("y_defl_front").provenance  # not a paper number


def test_readers_use_the_spec():
    s = benchmark_spec()
    q = measurement_quantizers()
    assert list(q) == list(s.measurement_names)
    assert q["y_defl_front"].bits == 12 and q["y_defl_front"].hi == 0.15 and q["y_acc_rear"].lo == -250.0
    # the toolkit's defaults (synth.realize.quantize may not import the application) equal the data file's
    assert quantize.MEASUREMENT_RANGES == {r.name: (r.lo, r.hi) for r in s.measurement_ranges}
    assert {k: (v.bits, v.lo, v.hi) for k, v in quantize.measurement_quantizers().items()} == \
        {k: (v.bits, v.lo, v.hi) for k, v in q.items()}
    assert NoiseConfig().bits == s.adc_bits
    assert NoiseConfig().ranges == {r.name: r.half_range for r in s.measurement_ranges}
    assert WeightsConfig().force_scale == s.peak_force.value
    assert ReductionConfig().max_order == s.sample_time.nc_max


def test_a_changed_copy_of_the_yaml_changes_what_spec_reads(tmp_path):
    path = tmp_path / "benchmark.yaml"
    shutil.copyfile(str(_packaged_yaml()), path)
    text = path.read_text(encoding="utf-8")
    for old, new in (
        ("ts_per_order2: 0.00004", "ts_per_order2: 0.00008"),
        ("adc_bits: 12\n", "adc_bits: 16\n"),
        ("peak_force: 100.0e3", "peak_force: 80.0e3"),
        ("y_acc_rear: {value: 250.0,", "y_acc_rear: {value: 300.0,"),
    ):
        assert text.count(old) == 1, old
        text = text.replace(old, new)
    path.write_text(text, encoding="utf-8")
    s = load_spec(path)
    # 0.002 + 0.00008 n² <= 0.01  ->  n <= 10
    assert s.sample_time.ts_per_order2 == 0.00008 and s.sample_time.nc_max == 10
    assert s.adc_bits == 16
    assert s.peak_force.value == 80e3
    assert s.measurement_range("y_acc_rear").hi == 300.0
    assert s.measurement_range("y_acc_front").hi == 250.0  # untouched entries stay
    assert measurement_quantizers(s)["y_acc_rear"].bits == 16 and measurement_quantizers(s)["y_acc_rear"].hi == 300.0
    # the packaged file is unchanged
    assert benchmark_spec().sample_time.nc_max == 14 and load_spec().adc_bits == 12


def test_nc_max_on_the_boundary():
    # 0.002 + 0.0001 n² = 0.01 exactly at n = sqrt(80): not an integer; at ts_max = 0.0026 n = sqrt(6) -> 2
    assert SampleTimeRule(0.002, 0.0001, 0.0026, "").nc_max == 2
    # exact boundary: 0.001 + 0.001 n² = 0.01 at n = 3 (admitted, within rounding)
    assert SampleTimeRule(0.001, 0.001, 0.01, "").nc_max == 3
    assert SampleTimeRule(0.01, 0.001, 0.01, "").nc_max == 0


def test_bad_inputs_raise_named_errors(tmp_path):
    with pytest.raises(ParameterError, match="ts_max"):
        SampleTimeRule(0.002, 0.00004, -1.0, "")
    with pytest.raises(ParameterError, match="ts_base"):
        SampleTimeRule(0.02, 0.00004, 0.01, "")
    with pytest.raises(ParameterError, match="n_c"):
        benchmark_spec().sample_time.min_sample_time(-1)
    with pytest.raises(SignalError, match="y_speed"):
        benchmark_spec().measurement_range("y_speed")
    path = tmp_path / "b.yaml"
    text = _packaged_yaml().read_text(encoding="utf-8")
    path.write_text(text.replace("adc_bits: 12\n", "adc_bits: twelve\n"), encoding="utf-8")
    with pytest.raises(ParameterError, match="adc_bits"):
        load_spec(path)
    path.write_text(text.replace("  ts_max: 0.01\n", ""), encoding="utf-8")
    with pytest.raises(ParameterError, match="realization.ts_max"):
        load_spec(path)
