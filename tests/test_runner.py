"""synth.study.runner.import_callable: the one resolver of "module:function" names (sweep runners,
baseline metric functions), with the caller's error type and messages that name the value."""

from __future__ import annotations

import math

import pytest

from synth.exceptions import ConfigError, ParameterError
from synth.study.regress import resolve_runner
from synth.study.runner import import_callable


def test_resolves_a_callable():
    assert import_callable("math:sqrt", "runner") is math.sqrt


@pytest.mark.parametrize("path, words", [
    ("math.sqrt", "must be 'module:function', got 'math.sqrt'"),
    ("no_such_module_xyz:f", "cannot be imported"),
    ("math:no_such_function", "cannot be imported"),
    ("math:pi", "is not callable"),
])
def test_bad_names_get_the_callers_error(path, words):
    with pytest.raises(ParameterError, match="runner") as info:
        import_callable(path, "runner")
    assert words in str(info.value)
    with pytest.raises(ConfigError, match="baseline runner"):
        resolve_runner(path)
