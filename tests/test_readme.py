"""Every ```python block of README.md runs as written.

A block whose first line is a comment starting with ``# slow:`` (the full truck design) runs only in
the slow suite; the others run in the fast suite, each in a fresh namespace, from the repository root.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"
#: first-line marker of a block that needs minutes (runs only under ``-m slow``)
SLOW_MARK = "# slow:"


def _blocks() -> list[tuple[int, str]]:
    text = README.read_text(encoding="utf-8")
    out = []
    for m in re.finditer(r"^```python\n(.*?)^```", text, re.S | re.M):
        out.append((text[: m.start()].count("\n") + 1, m.group(1)))
    return out


def _params():
    for line, code in _blocks():
        marks = [pytest.mark.slow] if code.lstrip().startswith(SLOW_MARK) else []
        yield pytest.param(code, id=f"README.md:{line}", marks=marks)


def test_readme_has_python_blocks():
    blocks = _blocks()
    assert blocks, "README.md has no ```python block"
    assert any(not code.lstrip().startswith(SLOW_MARK) for _, code in blocks)


@pytest.mark.parametrize("code", list(_params()))
def test_readme_block_runs(code, monkeypatch):
    monkeypatch.chdir(ROOT)
    exec(compile(code, str(README), "exec"), {"__name__": "readme"})
