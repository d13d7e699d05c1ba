"""The package's layers: the general toolkit never imports the benchmark application or the CLI.

``synth.lti``, ``synth.synthesis``, ``synth.realize``, ``synth.study`` and ``synth.youla`` are the toolkit; ``synth.benchmark``
is the DAF truck application built on it; ``synth.cli`` is the command line.  An import from the toolkit into
the application (at module level or inside a function) is a layering bug: this test reads every module's
syntax tree, so a function-local import is caught too.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1] / "synth"
TOOLKIT = ("lti", "synthesis", "realize", "study", "youla")
FORBIDDEN = ("synth.benchmark", "synth.cli")


def _imports(path: Path, root: Path = ROOT) -> list[tuple[int, str]]:
    tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
    pkg = ".".join(path.relative_to(root.parent).with_suffix("").parts[:-1])
    out = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out += [(node.lineno, a.name) for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = pkg.split(".")[: len(pkg.split(".")) - (node.level - 1)]
                mod = ".".join(base + ([node.module] if node.module else []))
            else:
                mod = node.module or ""
            out.append((node.lineno, mod))
    return out


@pytest.mark.parametrize("sub", TOOLKIT)
def test_toolkit_does_not_import_the_application(sub: str) -> None:
    files = sorted((ROOT / sub).rglob("*.py"))
    assert files, f"synth/{sub} has no modules"
    bad = [f"{p.relative_to(ROOT.parent)}:{line} imports {mod}"
           for p in files for line, mod in _imports(p)
           if any(mod == f or mod.startswith(f + ".") for f in FORBIDDEN)]
    assert not bad, "toolkit → application imports:\n" + "\n".join(bad)


def test_the_scanner_sees_function_local_and_relative_imports(tmp_path: Path) -> None:
    """The check above can fail: a relative, function-local import of the application is found."""
    root = tmp_path / "synth"
    (root / "lti").mkdir(parents=True)
    p = root / "lti" / "probe.py"
    p.write_text("def f():\n    from ..benchmark import truck\n    return truck\n", encoding="utf-8")
    assert (2, "synth.benchmark") in _imports(p, root)
