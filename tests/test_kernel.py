"""Lucy kernel (Eq. 2): normalisation, derivative, compact support, of the very
functions the engine's loops inline (w at q = min(r/h, 1), and w'/r)."""

import numpy as np
import pytest

from sph.engine.kernel import lucy_dw_over_r, lucy_w, lucy_w0


def w(r, h):
    return lucy_w(min(r / h, 1.0), lucy_w0(h))


def dw(r, h):
    return r * lucy_dw_over_r(min(r / h, 1.0), lucy_w0(h), h)


@pytest.mark.parametrize("h", [0.05, 0.09375, 1.0])
def test_normalised_over_the_plane(h):
    """2 pi int_0^h r w(r) dr = 1. Simpson on 20001 points of a degree-4
    polynomial is exact up to round-off, so 1e-12 is a fair tolerance."""
    r = np.linspace(0.0, h, 20001)
    f = 2 * np.pi * r * np.array([w(ri, h) for ri in r])
    simpson = (r[1] - r[0]) / 3 * (f[0] + f[-1] + 4 * f[1:-1:2].sum() + 2 * f[2:-1:2].sum())
    assert simpson == pytest.approx(1.0, abs=1e-12)


@pytest.mark.parametrize("q", [0.01, 0.2, 0.5, 0.77, 0.99])
def test_derivative_matches_finite_differences(q):
    """r w'(r)/r against a central difference of w with step 1e-6 h: the truncation
    error is O(step^2 w''') ~ 1e-12 relative, round-off ~ 1e-16/1e-6, so rtol 1e-7."""
    h = 0.09375
    r, eps = q * h, 1e-6 * h
    numeric = (w(r + eps, h) - w(r - eps, h)) / (2 * eps)
    assert dw(r, h) == pytest.approx(numeric, rel=1e-7)


def test_compact_support_and_smooth_edge():
    """w and w' vanish at and beyond h (the kernel and its slope are continuous there),
    and w(0) is the normalisation w0 (the self term of the density)."""
    h = 0.5
    w0 = lucy_w0(h)
    for r in (h, 1.5 * h):
        assert w(r, h) == 0.0 and dw(r, h) == 0.0
    assert dw(h * (1 - 1e-6), h) == pytest.approx(0.0, abs=1e-9 * w0 / h)
    assert w(0.0, h) == w0
