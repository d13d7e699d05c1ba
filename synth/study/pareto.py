"""Pareto fronts: the nondominated set of a finite set of points, and its plot.

All objectives are minimized. A point ``a`` dominates ``b`` when ``a ≤ b`` in every
objective and ``a < b`` in at least one; the nondominated (Pareto) set is the set of
points no other point dominates. Rows with a non-finite entry (failed points) are
never nondominated and never dominate.

The plot is rendered with matplotlib's Agg backend into PNG bytes; writing them is
the caller's business (:mod:`synth.results`).
"""

from __future__ import annotations

import io
from collections.abc import Sequence

import numpy as np

from synth.exceptions import DimensionError

__all__ = ["dominates", "nondominated", "pareto_plot"]


def dominates(a: Sequence[float], b: Sequence[float], *, rtol: float = 0.0) -> bool:
    """Whether ``a`` dominates ``b`` (minimization).

    Parameters
    ----------
    a, b : sequence of float
        Objective vectors of equal length.
    rtol : float
        Relative tolerance: ``a`` must be better than ``b`` by more than ``rtol·|b|`` in at
        least one objective and not worse by more than ``rtol·|b|`` in any (0: exact).

    Returns
    -------
    bool
    """
    a_ = np.asarray(a, float)
    b_ = np.asarray(b, float)
    if a_.shape != b_.shape or a_.ndim != 1:
        raise DimensionError(f"a and b must be 1-D of equal length, got shapes {a_.shape} and {b_.shape}")
    if not (np.all(np.isfinite(a_)) and np.all(np.isfinite(b_))):
        return False
    tol = rtol * np.abs(b_)
    return bool(np.all(a_ <= b_ + tol) and np.any(a_ < b_ - tol))


def nondominated(values: np.ndarray | Sequence[Sequence[float]], *, rtol: float = 0.0) -> np.ndarray:
    """Mask of the nondominated rows of ``values`` (minimization).

    Parameters
    ----------
    values : array_like, shape (n_points, n_objectives)
    rtol : float
        Relative tolerance of :func:`dominates` (points within ``rtol`` of each other do not
        dominate each other; 0 means exact comparison).

    Returns
    -------
    numpy.ndarray of bool, shape (n_points,)
        True for the nondominated points. Duplicated points are all nondominated.

    Raises
    ------
    DimensionError
        If ``values`` is not 2-D.
    """
    V = np.asarray(values, float)
    if V.ndim != 2:
        raise DimensionError(f"values must be 2-D (points × objectives), got shape {V.shape}")
    n = V.shape[0]
    finite = np.all(np.isfinite(V), axis=1)
    mask = finite.copy()
    for i in range(n):
        if not finite[i]:
            continue
        tol = rtol * np.abs(V[i])
        others = finite.copy()
        others[i] = False
        better_eq = np.all(V[others] <= V[i] + tol, axis=1)
        strictly = np.any(V[others] < V[i] - tol, axis=1)
        if np.any(better_eq & strictly):
            mask[i] = False
    return mask


def pareto_plot(
    values: np.ndarray | Sequence[Sequence[float]],
    names: Sequence[str],
    *,
    front: np.ndarray | Sequence[bool] | None = None,
    failed: np.ndarray | Sequence[bool] | None = None,
    labels: Sequence[str] | None = None,
    title: str | None = None,
) -> bytes:
    """PNG of the points and their front: one panel for two objectives, pairwise for more.

    Parameters
    ----------
    values : array_like, shape (n_points, n_objectives)
        Objective values (non-finite rows are not drawn).
    names : sequence of str
        Objective names (axis labels), one per column.
    front : array_like of bool, optional
        Nondominated mask (default: :func:`nondominated` of ``values``).
    failed : array_like of bool, optional
        Points that failed (infeasible, unverified); drawn as crosses where finite.
    labels : sequence of str, optional
        Short label per point, written beside the nondominated points.
    title : str, optional

    Returns
    -------
    bytes
        PNG image.

    Raises
    ------
    DimensionError
        Fewer than two objectives or a ``names`` / ``values`` mismatch.
    """
    import matplotlib

    matplotlib.use("Agg", force=False)
    from matplotlib.figure import Figure

    V = np.asarray(values, float).reshape(len(values), -1) if len(values) else np.zeros((0, len(names)))
    m = V.shape[1]
    if m < 2:
        raise DimensionError(f"a Pareto plot needs at least two objectives, got {m}")
    if len(names) != m:
        raise DimensionError(f"names must have one entry per objective ({m}), got {len(names)}")
    fr = nondominated(V) if front is None else np.asarray(front, bool)
    bad = np.zeros(V.shape[0], bool) if failed is None else np.asarray(failed, bool)
    finite = np.all(np.isfinite(V), axis=1)
    pairs = [(i, j) for i in range(m) for j in range(i + 1, m)]
    ncols = 1 if m == 2 else min(3, len(pairs))
    nrows = -(-len(pairs) // ncols)
    fig = Figure(figsize=(5.2 * ncols, 4.2 * nrows), dpi=110)
    for k, (i, j) in enumerate(pairs):
        ax = fig.add_subplot(nrows, ncols, k + 1)
        dom = finite & ~fr & ~bad
        ax.scatter(V[dom, i], V[dom, j], s=22, c="0.6", label="dominated")
        fl = finite & bad
        if np.any(fl):
            ax.scatter(V[fl, i], V[fl, j], s=30, marker="x", c="tab:red", label="failed / unverified")
        nd = finite & fr & ~bad
        order = np.argsort(V[nd, i])
        ax.plot(V[nd, i][order], V[nd, j][order], "-o", c="tab:blue", ms=5, label="nondominated")
        if labels is not None:
            for p in np.flatnonzero(nd):
                ax.annotate(str(labels[p]), (V[p, i], V[p, j]), fontsize=7, xytext=(3, 3),
                            textcoords="offset points")
        ax.set_xlabel(names[i])
        ax.set_ylabel(names[j])
        ax.grid(True, alpha=0.3)
        if k == 0:
            ax.legend(fontsize=8)
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png")
    return buf.getvalue()
