"""Writing results: the only module besides the CLI that touches files.

Every file is written atomically (a temporary file in the same folder, then
:func:`os.replace`), so an interrupted run never leaves a half-written file and
nothing already computed is lost.
"""

from __future__ import annotations

import json
import math
import os
import platform
import tempfile
from dataclasses import asdict, is_dataclass
from pathlib import Path
from typing import Any

import numpy as np

__all__ = ["atomic_write", "write_json", "read_json", "to_jsonable", "versions", "system_to_dict"]


def atomic_write(path: str | Path, data: str | bytes) -> Path:
    """Write ``data`` to ``path`` atomically; create parent folders as needed."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    mode = "wb" if isinstance(data, bytes) else "w"
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, mode) as fh:
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        raise
    return path


def to_jsonable(obj: Any) -> Any:
    """Convert numpy arrays / scalars, dataclasses, tuples and non-finite floats for JSON.

    Non-finite floats become the strings ``"inf"``, ``"-inf"``, ``"nan"`` so the
    files stay strict JSON.
    """
    if is_dataclass(obj) and not isinstance(obj, type):
        return to_jsonable(asdict(obj))
    if isinstance(obj, dict):
        return {str(k): to_jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [to_jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        if np.iscomplexobj(obj):
            return {"real": to_jsonable(obj.real), "imag": to_jsonable(obj.imag)}
        return to_jsonable(obj.tolist())
    if isinstance(obj, (np.bool_,)):
        return bool(obj)
    if isinstance(obj, (np.integer,)):
        return int(obj)
    if isinstance(obj, (float, np.floating)):
        f = float(obj)
        if math.isnan(f):
            return "nan"
        if math.isinf(f):
            return "inf" if f > 0 else "-inf"
        return f
    if isinstance(obj, complex):
        return {"real": obj.real, "imag": obj.imag}
    return obj


def write_json(path: str | Path, obj: Any) -> Path:
    """Atomically write ``obj`` as indented, strict JSON."""
    return atomic_write(path, json.dumps(to_jsonable(obj), indent=2, allow_nan=False) + "\n")


def read_json(path: str | Path) -> Any:
    """Read a JSON file written by :func:`write_json`."""
    return json.loads(Path(path).read_text())


def system_to_dict(sys) -> dict:
    """State-space matrices with signal names (``A, B, C, D, dt, inputs, outputs, states``)."""
    return {
        "A": np.asarray(sys.A, float),
        "B": np.asarray(sys.B, float),
        "C": np.asarray(sys.C, float),
        "D": np.asarray(sys.D, float),
        "dt": 0.0 if sys.dt in (0, None) else float(sys.dt) if sys.dt is not True else True,
        "inputs": list(sys.input_labels),
        "outputs": list(sys.output_labels),
        "states": list(sys.state_labels),
    }


def versions() -> dict[str, str]:
    """Versions of Python, synth and the numerical libraries, for reproducibility."""
    import importlib.metadata as md

    out = {"python": platform.python_version(), "platform": platform.platform()}
    for pkg in ("synth", "numpy", "scipy", "cvxpy", "clarabel", "control", "slycot", "pydantic", "matplotlib"):
        try:
            out[pkg] = md.version(pkg)
        except md.PackageNotFoundError:
            out[pkg] = "not installed"
    return out
