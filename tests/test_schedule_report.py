"""Tests of synth.benchmark.schedule_report: the comfort-against-load series read from the summaries of
synth tune and the limit records (no recomputation), and the plot."""

from __future__ import annotations

import pytest

from synth.benchmark.schedule_report import comfort_series, comfort_vs_load_png, limit_series, passive_series
from synth.exceptions import ParameterError


def _held(c, ok):
    return {"comfort": c, "improvement": 0.0, "holds_limits_except_power_references": ok, "holds_every_limit": False,
            "failed": []}


SCHEDULE = {"evaluation": {
    "1.0": {"passive": 1.0117, "fixed": _held(0.961, False), "scheduled": _held(0.90, True)},
    "0.0": {"passive": 1.1193, "fixed": _held(1.006, False), "scheduled": _held(1.01, True)},
    "0.5": {"passive": 1.0129, "fixed": {"unstable": "x"}, "scheduled": _held(0.95, False)},
}}
FIXED = {"evaluation": {"0.0": {"tuned": {**_held(1.02, True), "passive": 1.1193}},
                        "1.0": {"tuned": {**_held(0.96, True), "passive": 1.0117}}}}


def _limit(load, value, sample_time=None, road="minor", factors=()):
    return ("f", {"value": value, "problem": {"load": load, "v": 25.0, "road": road, "sample_time": sample_time,
                                              "factors": list(factors)}})


def test_series_are_the_written_numbers_sorted_by_load():
    s = comfort_series(SCHEDULE, "scheduled", "K")
    assert s.loads == (0.0, 0.5, 1.0) and s.comfort == (1.01, 0.95, 0.90) and s.held == (True, False, True)
    f = comfort_series(SCHEDULE, "fixed", "start")  # an unstable entry has no comfort: left out
    assert f.loads == (0.0, 1.0)
    p = passive_series(SCHEDULE)
    assert p.comfort == (1.1193, 1.0129, 1.0117)
    assert passive_series(FIXED).comfort == (1.1193, 1.0117)  # a fixed tune: passive in each form's entry


def test_limit_series_keeps_continuous_records_of_the_road_and_the_lowest_per_load():
    recs = [_limit(0.0, 0.916), _limit(0.0, 0.911), _limit(1.0, 0.786, sample_time=0.00984),
            _limit(1.0, 0.780), _limit(0.5, 0.7, road="motorway"), _limit(0.5, 0.6, factors=[["m", 1.1]])]
    s = limit_series(recs)
    assert s.loads == (0.0, 1.0) and s.comfort == (0.911, 0.780)


def test_bad_summaries_are_named():
    with pytest.raises(ParameterError, match="my.json"):
        comfort_series({"x": 1}, "scheduled", "K", what="my.json")
    with pytest.raises(ParameterError, match="no evaluated controller named 'nope'"):
        comfort_series(SCHEDULE, "nope", "K")


def test_plot_is_a_png():
    png = comfort_vs_load_png([passive_series(SCHEDULE), comfort_series(SCHEDULE, "scheduled", "K"),
                               limit_series([_limit(0.0, 0.911), _limit(1.0, 0.78)])], title="t")
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 5000
