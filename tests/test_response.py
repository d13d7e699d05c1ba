"""The one quadrature rule of the RMS integrals (synth.lti.response.quadrature_weights / integrate)."""

from __future__ import annotations

import numpy as np
import pytest

from synth.exceptions import DimensionError, ParameterError
from synth.lti.response import frequency_grid, integrate, quadrature_weights


def test_trapezoid_error_is_the_stated_bound_exactly_for_a_parabola():
    """On an interval of width h the trapezoid rule errs by h³ f''/12: for f = x² (f'' = 2) the total
    error is exactly Σ h³/6 (the bound of the docstring, attained), on an irregular grid."""
    x = frequency_grid(0.5, 300.0, delay=0.3)  # log grid and a linear delay-ripple part
    h = np.diff(x)
    exact = (x[-1] ** 3 - x[0] ** 3) / 3.0
    err = float(integrate(x**2, x)) - exact
    assert err == pytest.approx(float(np.sum(h**3)) / 6.0, rel=1e-6)


def test_weights_are_nonnegative_and_exact_for_linear_functions():
    rng = np.random.default_rng(3)
    x = np.cumsum(rng.uniform(1e-3, 1.0, 200))
    w = quadrature_weights(x)
    assert np.all(w > 0)  # a variance Σ w |z|² is a sum of squares (the limit's cones need it)
    assert w.sum() == pytest.approx(x[-1] - x[0], rel=1e-13)
    assert float(w @ (3.0 * x - 2.0)) == pytest.approx(1.5 * (x[-1] ** 2 - x[0] ** 2) - 2.0 * (x[-1] - x[0]), rel=1e-12)
    # batched along axis 0, as the evaluation integrates several spectra at once
    Y = np.stack([x, 2.0 * x], axis=1)
    assert np.allclose(integrate(Y, x), [w @ x, 2.0 * (w @ x)], rtol=1e-14)


def test_bad_grids_are_refused():
    with pytest.raises(ParameterError, match="strictly increasing"):
        quadrature_weights([0.0, 1.0, 1.0, 2.0])
    with pytest.raises(DimensionError, match="at least 2 points"):
        quadrature_weights([1.0])
