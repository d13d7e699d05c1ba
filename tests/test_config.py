"""Configuration schema: every field's bad value gets its message, typos are caught."""

from __future__ import annotations

import copy
from pathlib import Path

import pytest
import yaml

from synth.benchmark.config import config_hash, load_config, parse_config
from synth.exceptions import ConfigError

ROOT = Path(__file__).resolve().parents[1]
PROBLEMS = sorted((ROOT / "problems").glob("*.yaml"))

BASE = {
    "name": "t",
    "objectives": [{"kind": "h2", "w": ["road"], "z": ["comfort"], "weight": 1.0}],
}


def with_(path: str, value):
    """BASE with the dotted ``path`` set to ``value`` (list indices as integers)."""
    data = copy.deepcopy(BASE)
    keys = path.split(".")
    node = data
    for k in keys[:-1]:
        k = int(k) if k.isdigit() else k
        if isinstance(node, dict) and k not in node:
            node[k] = {}
        node = node[k]
    last = keys[-1]
    node[int(last) if last.isdigit() else last] = value
    return data


@pytest.mark.parametrize("path", PROBLEMS, ids=lambda p: p.name)
def test_shipped_problems_validate(path):
    cfg = load_config(path)
    assert cfg.name == path.stem or cfg.name
    assert cfg.objectives


BAD = [
    # (dotted path, bad value, location expected in the message, words expected)
    ("truck.load", 1.3, "truck.load", "less than or equal to 1"),
    ("truck.load", -0.1, "truck.load", "greater than or equal to 0"),
    ("truck.design_dof", 7, "truck.design_dof", "10"),
    ("truck.factors", {"M_tt": 1.1}, "truck.factors", "M_tt"),
    ("truck.factors", {"M_t": -1.0}, "truck.factors.M_t", "greater than 0"),
    ("speed", 0.0, "speed", "greater than 0"),
    ("speed", "fast", "speed", "number"),
    ("road.class", "gravel", "road.class", "minor"),
    ("road.band", [100.0, 10.0], "road.band", "low < high"),
    ("road.filter_order", 2, "road.filter_order", "greater than or equal to 3"),
    ("road.delays.treatment", "exact", "road.delays.treatment", "pade"),
    ("noise.bits", 2, "noise.bits", "greater than or equal to 4"),
    ("noise.ranges", {"y_defl_front": 0.15}, "noise.ranges", "missing range"),
    ("objectives.0.kind", "h3", "objectives[0].kind", "h2"),
    ("objectives.0.z", ["comfrt"], "objectives[0].z", "comfrt"),
    ("objectives.0.w", ["rode"], "objectives[0].w", "rode"),
    ("objectives.0.bound", -1.0, "objectives[0].bound", "greater than 0"),
    ("solver.name", "OSQP", "solver.name", "CLARABEL"),
    ("solver.backoff", 0.9, "solver.backoff", "less than or equal to 0.5"),
    ("solver.refine", "sometimes", "solver.refine", "auto"),
    ("reduction.max_order", 15, "reduction.max_order", "less than or equal to 14"),
    ("discretization.Ts", 0.02, "discretization.Ts", "less than or equal to 0.01"),
    ("evaluation.pulses", ["giant"], "evaluation.pulses[0]", "tiny"),
    ("evaluation.loads", [1.5], "evaluation.loads[0]", "less than or equal to 1"),
]


@pytest.mark.parametrize("path,value,loc,words", BAD, ids=[f"{b[0]}={b[1]!r}" for b in BAD])
def test_bad_values_named(path, value, loc, words):
    with pytest.raises(ConfigError) as info:
        parse_config(with_(path, value))
    msg = str(info.value)
    assert loc in msg, msg
    assert words in msg, msg
    assert any(p[0].startswith(loc) for p in info.value.problems)


@pytest.mark.parametrize("path", ["truck.lod", "objectives.0.wieght", "solvr", "road.delays.ordr"])
def test_typo_in_key_is_caught(path):
    with pytest.raises(ConfigError) as info:
        parse_config(with_(path, 1))
    assert "unknown key" in str(info.value)
    assert path.split(".")[-1] in str(info.value)


def test_every_problem_reported_at_once():
    data = with_("truck.load", 2.0)
    data["speed"] = -1
    data["solvr"] = {}
    with pytest.raises(ConfigError) as info:
        parse_config(data)
    locs = [p[0] for p in info.value.problems]
    assert {"truck.load", "speed", "solvr"} <= set(locs)


def test_objective_needs_weight_or_bound():
    data = copy.deepcopy(BASE)
    data["objectives"].append({"kind": "star", "w": ["pulse"], "z": ["defl_susp_rear"]})
    with pytest.raises(ConfigError, match="objectives\\[1\\].*weight.*bound"):
        parse_config(data)


def test_missing_file_is_a_clear_error(tmp_path):
    with pytest.raises(ConfigError, match="does not exist"):
        load_config(tmp_path / "nope.yaml")


def test_invalid_yaml_is_a_clear_error(tmp_path):
    f = tmp_path / "bad.yaml"
    f.write_text("name: [unclosed\n")
    with pytest.raises(ConfigError, match="not valid YAML"):
        load_config(f)


def test_hash_is_of_the_resolved_config(tmp_path):
    a = parse_config(BASE)
    explicit = copy.deepcopy(BASE)
    explicit["speed"] = 25.0  # the default, written out
    b = parse_config(explicit)
    assert config_hash(a) == config_hash(b)
    c = parse_config(with_("speed", 20.0))
    assert config_hash(a) != config_hash(c)


def test_overrides_deep_merge(tmp_path):
    f = tmp_path / "p.yaml"
    f.write_text(yaml.safe_dump(BASE))
    cfg = load_config(f, overrides={"truck": {"load": 0.0}})
    assert cfg.truck.load == 0.0
    assert cfg.speed == 25.0
