"""Share of the attainable comfort improvement: formula, problem matching, discovery, the written section.

No design is run here: the evaluation of the committed H2 default design (results/h2_default/summary.json)
is rebuilt from its figures, and the committed limits (results/limit/default_load*/limit.json) are the
real records.  Tests named ``test_committed_files_*`` check those committed files (they are regression
checks of results/, not correctness tests) and FAIL when a file is missing.  The end-to-end `synth run --limit` check rides on the fast run of tests/test_pipeline.py.
"""

from __future__ import annotations

import copy
import json
import math
from pathlib import Path

import pytest

from synth.benchmark.attainable import (
    Attainable,
    AttainableEntry,
    attainable,
    attainable_fraction,
    limit_verified,
    match_limit,
)
from synth.benchmark.config import load_config
from synth.benchmark.evaluate import Evaluation, Figure, Scenario
from synth.exceptions import ParameterError
from synth.benchmark.limit import LimitProblem
from synth.benchmark.pipeline import DesignEvaluation
from synth.benchmark.report import attainable_markdown
from synth.results import read_limit_records, to_jsonable

ROOT = Path(__file__).resolve().parents[1]
DEFAULT = ROOT / "problems" / "h2_default.yaml"
FAST = ROOT / "problems" / "fast.yaml"
LIMITS = ROOT / "results" / "limit"


def _committed(path: Path) -> Path:
    """A committed result file; a missing one FAILS the test (these are checks of the committed files)."""
    assert path.is_file(), f"committed result {path.relative_to(ROOT)} is missing (regenerate it, see README)"
    return path


def _record(name: str) -> dict:
    return json.loads(_committed(LIMITS / name / "limit.json").read_text())


@pytest.fixture(scope="module")
def passive_loaded() -> float:
    """Passive loaded weighted cabin RMS on the minor road at 25 m/s, recomputed (docs/benchmark.md §7: 1.012)."""
    from synth.benchmark.evaluate import evaluate

    v = evaluate(None, loads=(1.0,), roads=("minor",), pulses=()).figure("rms_acc_cabin_w", load=1.0, road="minor").value
    assert v == pytest.approx(1.012, abs=5e-4)  # the printed reference, to its last digit
    return v


def limit_record(cfg, load: float, *, value: float, passive: float, passed: bool = True) -> dict:
    """A hand-written limit.json for the problem of `cfg` at `load`, as ``synth limit`` writes it."""
    problem = LimitProblem.from_config(cfg, load=load)
    return to_jsonable({
        "source": "hand-written",
        "problem": {k: getattr(problem, k) for k in problem.__dataclass_fields__ if k != "road_filter"},
        "value": value, "passive": passive, "improvement": 1 - value / passive,
        "verification": {"stable": True, "passed": passed, "worst_peak_ratio": 1.004},
    })


def _default_evaluation() -> DesignEvaluation:
    """The evaluation of results/h2_default/ rebuilt from its summary.json (comfort figures only)."""
    s = json.loads(_committed(ROOT / "results" / "h2_default" / "summary.json").read_text())
    groups: dict[tuple[str, float], list[Figure]] = {}
    for f in s["evaluation"]["figures"]:
        if f["name"] != "rms_acc_cabin_w":
            continue
        fig = Figure(name=f["name"], scenario=Scenario(load=f["load"], v=f["v"], road=f["road"]),
                     value=f["value"], unit=f["unit"], kind=f["kind"], passive_value=f["passive_value"],
                     improvement=f["improvement"])
        groups.setdefault((f["form"], float(f["load"])), []).append(fig)
    evs = tuple((form, load, Evaluation(figures=tuple(figs), form=form)) for (form, load), figs in groups.items())
    return DesignEvaluation(evaluations=evs, instabilities=())


# ------------------------------------------------------------------------------ the formula
def test_fraction_on_known_numbers():
    assert attainable_fraction(0.9, 1.0, 0.8) == pytest.approx(0.5)
    assert attainable_fraction(0.8, 1.0, 0.8) == pytest.approx(1.0)
    assert attainable_fraction(1.0, 1.0, 0.8) == pytest.approx(0.0)
    assert attainable_fraction(1.1, 1.0, 0.8) == pytest.approx(-0.5)  # worse than passive: negative
    assert attainable_fraction(0.7, 1.0, 0.8) == pytest.approx(1.5)   # beyond the limit: above 1


@pytest.mark.parametrize("args", [(0.9, 1.0, 1.0), (0.9, 1.0, 1.2), (math.nan, 1.0, 0.8), (0.9, math.inf, 0.8)])
def test_fraction_undefined_raises(args):
    with pytest.raises(ParameterError):
        attainable_fraction(*args)


# ------------------------------------------------------------------------------ the same problem?
def test_committed_files_limits_match_the_default_problem():
    # real regression check: the committed limits are limits of problems/h2_default.yaml (and of
    # problems/default.yaml: the same truck, road, noise and pulses)
    cfg = load_config(DEFAULT)
    for load, name in ((1.0, "default_load1"), (0.0, "default_load0")):
        m = match_limit(_record(name), cfg, load=load)
        assert m.matched, m.reasons
        assert m.reasons == () and m.conditions == ()


def test_fast_problem_has_the_same_limit_problem():
    # the limit is a property of the spec, not of the design model: the fast (4-DOF design) problem
    # has the default problem's limit
    assert match_limit(_record("default_load1"), load_config(FAST), load=1.0).matched


def test_other_load_or_speed_is_rejected_with_a_reason():
    cfg = load_config(DEFAULT)
    m = match_limit(_record("default_load0"), cfg, load=1.0)
    assert not m.matched and m.reasons == ("load: limit 0, configuration 1",)
    rec = _record("default_load1")
    rec["problem"]["v"] = 20.0
    m = match_limit(rec, cfg, load=1.0)
    assert not m.matched and len(m.reasons) == 1 and m.reasons[0].startswith("v: limit 20")
    other = cfg.model_copy(update={"speed": 20.0})
    assert match_limit(rec, other, load=1.0).matched


@pytest.mark.parametrize(
    "field, value, word",
    [("road", "motorway", "road"), ("pulses", ["tiny", "huge"], "pulses"), ("k_sigma", 2.0, "k_sigma"),
     ("k_sigma", None, "k_sigma"), ("force_limit", 90e3, "force_limit"), ("factors", [["m_cabin", 1.1]], "factors"),
     ("ranges", [0.15, 0.15, 250.0, 200.0], "ranges")],
)
def test_each_spec_field_is_compared(field, value, word):
    rec = _record("default_load1")
    rec["problem"][field] = value
    m = match_limit(rec, load_config(DEFAULT), load=1.0)
    assert not m.matched and m.reasons[0].startswith(word + ":")


def test_noise_within_rtol_and_pulse_order_free():
    cfg = load_config(DEFAULT)
    rec = _record("default_load1")
    rec["problem"]["noise"] = [x * (1 + 5e-7) for x in rec["problem"]["noise"]]
    rec["problem"]["pulses"] = list(reversed(rec["problem"]["pulses"]))
    assert match_limit(rec, cfg, load=1.0).matched
    rec["problem"]["noise"] = [x * 1.01 for x in rec["problem"]["noise"]]
    m = match_limit(rec, cfg, load=1.0)
    assert not m.matched and m.reasons[0].startswith("noise:")
    bits10 = cfg.model_copy(update={"noise": cfg.noise.model_copy(update={"bits": 10})})
    assert not match_limit(_record("default_load1"), bits10, load=1.0).matched


def test_digital_limit_matches_by_noise_variance_and_says_so():
    # as LimitProblem.digital(Ts) writes it: the same quantization variance, white to π/Ts
    cfg = load_config(DEFAULT)
    rec = _record("default_load1")
    band = math.pi / 0.006
    p = rec["problem"]
    p.update(sample_time=0.006, delay_samples=1, max_sensitivity=2.0, noise_band=band,
             noise=[x * p["noise_band"] / band for x in p["noise"]])
    m = match_limit(rec, cfg, load=1.0)
    assert m.matched, m.reasons
    assert any("Ts = 6 ms" in c for c in m.conditions) and any("max_sensitivity" in c for c in m.conditions)
    p["noise"] = [x * 1.01 for x in p["noise"]]
    assert match_limit(rec, cfg, load=1.0).reasons[0].startswith("noise:")


@pytest.mark.parametrize("record", [[1, 2], {"value": 0.7}, {"problem": {"load": 1.0}, "value": "x", "passive": 1.0},
                                    {"problem": {"load": 1.0}, "value": 0.7}, "text"])
def test_not_a_limit_record_is_a_reason_not_a_crash(record):
    m = match_limit(record, load_config(DEFAULT), load=1.0)
    assert not m.matched and m.reasons[0].startswith("not a limit record")


def test_missing_spec_field_is_a_mismatch():
    rec = _record("default_load1")
    del rec["problem"]["k_sigma"]
    assert match_limit(rec, load_config(DEFAULT), load=1.0).reasons == ("k_sigma: not in the limit record",)


def test_verification_flag():
    assert limit_verified(_record("default_load1")) == (True, None)
    ok, note = limit_verified({"verification": {"passed": False, "worst_peak_ratio": 1.3}})
    assert not ok and "failed its verification" in note and "1.3" in note
    assert limit_verified({"verification": None})[0] is False


# ------------------------------------------------------------------------------ reading the files
def test_read_limit_records_folder_file_and_dedupe(tmp_path):
    records, warnings = read_limit_records([LIMITS, LIMITS / "default_load1" / "limit.json"])
    assert warnings == []
    names = [Path(f).parent.name for f, _ in records]
    assert {"default_load0", "default_load1"} <= set(names)
    assert len(names) == len(set(names))  # the file named twice is read once
    assert read_limit_records([tmp_path / "absent"]) == ([], [])  # missing folder: silently nothing


def test_malformed_file_gives_one_warning_not_a_crash(tmp_path):
    bad = tmp_path / "broken" / "limit.json"
    bad.parent.mkdir()
    bad.write_text('{"value": 0.7, ')
    good = tmp_path / "ok" / "limit.json"
    good.parent.mkdir()
    good.write_text(json.dumps(_record("default_load1")))
    records, warnings = read_limit_records([tmp_path])
    assert [f for f, _ in records] == [str(good)]
    assert len(warnings) == 1 and str(bad) in warnings[0] and "not valid JSON" in warnings[0]


# ------------------------------------------------------------------------------ the section
def test_committed_files_default_design_beside_the_limits(passive_loaded):
    """The committed default design beside the committed continuous limits (a check of the committed
    files, not of correctness: every number is read from results/, none is typed in; the passive
    value is recomputed)."""
    cfg = load_config(DEFAULT)
    records, _ = read_limit_records([LIMITS / "default_load1", LIMITS / "default_load0"])
    att = attainable(cfg, _default_evaluation(), records)
    assert att.rejected == ()
    e1, e0 = att.entries  # in the order of evaluation.loads: loaded, then unloaded
    assert (e1.load, e0.load) == (1.0, 0.0) and e1.verified and e0.verified
    # the files hold today's passive truck (results/default regenerated with the trapezoid rule)
    assert e1.passive == pytest.approx(passive_loaded, rel=1e-9)
    rec1 = _record("default_load1")
    assert e1.limit == pytest.approx(rec1["value"])
    assert e1.realized == pytest.approx((e1.passive - e1.design["discrete"]) / (e1.passive - e1.limit))
    assert 0.0 < e1.realized < 1.0 and 0.0 < e1.fraction["full"] < 1.0  # better than passive, short of the limit
    line = att.lines()[0]
    assert line.startswith(f"load 1: realized design reaches {100 * e1.realized:.0f} % of the attainable comfort improvement")
    assert f"limit {rec1['value']:.4f} m/s²" in line and "default_load1" in line and "UNVERIFIED" not in line

    d = att.to_dict()
    json.dumps(to_jsonable(d), allow_nan=False)
    row = d["entries"][0]
    assert row["file"].endswith("default_load1/limit.json") and row["verified"] is True
    assert set(row["design"]) == {"full", "reduced", "discrete"} and row["fraction"]["discrete"] == e1.realized
    assert row["limit"] == pytest.approx(rec1["value"]) and row["passive"] == e1.passive

    md = "\n".join(attainable_markdown(att))
    assert "## Limit of performance" in md and "discrete (realized)" in md
    change = f"−{100 * rec1['improvement']:.1f} %"  # below passive: a true minus (synth.benchmark.report.format_change)
    assert f"| 1 | minor | 1.012 | {rec1['value']:.4f} ({change}) | yes |" in md


def test_committed_files_digital_limit_matches_the_same_problem():
    """The committed digital limit (synth limit --order 14) is a limit of the same spec: matched, its
    sampling reported as a condition.  Fails if the file is missing."""
    from synth.benchmark.spec import sample_time

    cfg = load_config(DEFAULT)
    m = match_limit(_record("default_digital_load1"), cfg, load=1.0)
    assert m.matched, m.reasons
    # --order 14 runs at eq. 4's sample time for n_c = 14 (9.84 ms)
    assert any(f"digital controller at Ts = {1e3 * sample_time(14):.2f} ms" in c for c in m.conditions), m.conditions


def test_section_rejects_other_problems_and_flags_unverified(tmp_path):
    cfg = load_config(DEFAULT)
    ev = _default_evaluation()
    unverified = _record("default_load1")
    unverified["verification"]["passed"] = False
    faster = _record("default_load1")
    faster["problem"]["v"] = 30.0
    half = _record("default_load1")
    half["problem"]["load"] = 0.5
    other_model = _record("default_load0")
    other_model["passive"] = 1.2
    att = attainable(cfg, ev, [("u.json", unverified), ("v.json", faster), ("h.json", half),
                               ("m.json", other_model), ("x.json", [])])
    assert [e.file for e in att.entries] == ["u.json"]
    e = att.entries[0]
    assert not e.verified and "failed its verification" in e.notes[0]
    assert e.realized == pytest.approx((e.passive - e.design["discrete"]) / (e.passive - unverified["value"]))  # reported anyway
    assert "limit UNVERIFIED" in att.lines()[0]
    reasons = dict(att.rejected)
    assert reasons["v.json"].startswith("not the same problem: v: limit 30")
    assert "load 0.5 is not evaluated" in reasons["h.json"]
    assert "passive comfort differs" in reasons["m.json"]
    assert reasons["x.json"].startswith("not a limit record")
    md = "\n".join(attainable_markdown(att))
    assert "**no**" in md and "not used: `v.json`" in md


def test_section_without_evaluation_and_when_nothing_found():
    cfg = load_config(DEFAULT)
    att = attainable(cfg, None, [("l.json", _record("default_load1"))])
    (e,) = att.entries
    assert e.realized is None and e.design == {"full": None, "reduced": None, "discrete": None}
    assert "not evaluated" in att.lines()[0]
    empty = attainable(cfg, _default_evaluation(), [])
    assert empty == Attainable() and attainable_markdown(empty) == [] and empty.lines() == []
    assert empty.to_dict() == {"figure": "rms_acc_cabin_w", "entries": [], "rejected": []}


def test_unstable_realized_form_is_said():
    cfg = load_config(DEFAULT)
    ev = _default_evaluation()
    ev = DesignEvaluation(evaluations=tuple(t for t in ev.evaluations if t[:2] != ("discrete", 0.0)),
                          instabilities=(("discrete", 0.0, "largest pole real part 7.3 1/s"),))
    rec = _record("default_load0")
    att = attainable(cfg, ev, [("l.json", rec)])
    (e,) = att.entries
    assert e.unstable == ("discrete",) and e.realized is None and e.fraction["full"] is not None
    assert att.lines()[0].startswith(f"load 0: realized design UNSTABLE at this load (limit {rec['value']:.4f} m/s²")
    assert e.to_dict()["unstable"] == ["discrete"]


def test_design_beating_the_limit_is_noted():
    cfg = load_config(DEFAULT)
    rec = _record("default_load1")
    ev = _default_evaluation()
    realized = next(f.value for form, load, e in ev.evaluations if (form, load) == ("discrete", 1.0)
                    for f in e.figures if f.scenario.road == "minor")
    rec["value"] = realized + 0.01  # a "limit" above the realized design
    (e,) = attainable(cfg, ev, [("l.json", rec)]).entries
    assert e.realized > 1 and any("beats the limit" in n for n in e.notes)


def test_hand_written_record_matches_its_config(passive_loaded):
    # the helper tests/test_pipeline.py uses for the end-to-end run
    cfg = load_config(FAST)
    rec = limit_record(cfg, 1.0, value=0.78, passive=passive_loaded)
    assert match_limit(copy.deepcopy(rec), cfg, load=1.0).matched
    assert isinstance(attainable(cfg, None, [("r", rec)]).entries[0], AttainableEntry)


def test_run_with_missing_limit_path_fails_before_designing(tmp_path):
    from typer.testing import CliRunner

    import synth.cli as cli
    from synth.cli.run import EXIT_ERROR

    cli._register()
    res = CliRunner().invoke(cli.app, ["run", str(FAST), "--out", str(tmp_path / "o"),
                                       "--limit", str(tmp_path / "none.json")])
    assert res.exit_code == EXIT_ERROR and "--limit" in res.output and "no such file" in res.output
    assert not (tmp_path / "o").exists()
