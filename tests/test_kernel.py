"""The kernels (Lucy's Eq. 2 and the others of sph.engine.kernel): normalisation,
derivative, compact support, of the very functions the engine's loops inline
(w at q = min(r/h, 1), and w'/r), and against their textbook forms."""

from pathlib import Path

import numpy as np
import pytest
import yaml

from sph.engine.forces import VISCOUS_FORCES
from sph.engine.kernel import KERNELS, kernel_w0

from . import reference

ALL = list(KERNELS)


def w(kernel, r, h):
    return KERNELS[kernel].w(min(r / h, 1.0), kernel_w0(kernel, h))


def dw(kernel, r, h):
    return r * KERNELS[kernel].dw_over_r(min(r / h, 1.0), kernel_w0(kernel, h), h)


@pytest.mark.parametrize("kernel", ALL)
@pytest.mark.parametrize("h", [0.05, 0.09375, 1.0])
def test_normalised_over_the_plane(kernel, h):
    """2 pi int_0^h r w(r) dr = 1. Simpson on 60001 points, whose panels end on the
    splines' joints (q = 1/3, 1/2, 2/3): on each smooth piece of degree <= 6 its
    error is ~ (h/30000)^4, so 1e-12 is a fair tolerance."""
    r = np.linspace(0.0, h, 60001)
    f = 2 * np.pi * r * np.array([w(kernel, ri, h) for ri in r])
    simpson = (r[1] - r[0]) / 3 * (f[0] + f[-1] + 4 * f[1:-1:2].sum() + 2 * f[2:-1:2].sum())
    assert simpson == pytest.approx(1.0, abs=1e-12)


@pytest.mark.parametrize("kernel", ALL)
@pytest.mark.parametrize("q", [0.01, 0.2, 0.45, 0.6, 0.77, 0.99])
def test_derivative_matches_finite_differences(kernel, q):
    """r w'(r)/r against a central difference of w with step 1e-6 h, away from the
    joints: the truncation error is O(step^2 w''') ~ 1e-12 relative, round-off
    ~ 1e-16/1e-6, so rtol 1e-7."""
    h = 0.09375
    r, eps = q * h, 1e-6 * h
    numeric = (w(kernel, r + eps, h) - w(kernel, r - eps, h)) / (2 * eps)
    assert dw(kernel, r, h) == pytest.approx(numeric, rel=1e-7)


@pytest.mark.parametrize("kernel", ALL)
def test_same_as_the_textbook_form(kernel):
    """The engine's forms (joints as truncated powers, 1/q cancelled near q = 0) equal
    the textbook piecewise ones of tests/reference.py at 2001 radii, the joints and
    their neighbourhoods included, to 1e-12 of w0 (resp. w0 / h)."""
    h = 0.09375
    w0 = kernel_w0(kernel, h)
    r = np.concatenate([np.linspace(0.0, 1.2 * h, 2001),
                        h * np.array([1, 2]) / 3 + 1e-12 * h, h * np.array([1, 2]) / 3 - 1e-12 * h,
                        [0.5 * h * (1 + 1e-12), 0.5 * h * (1 - 1e-12)]])
    want_w, want_dw = reference.KERNELS[kernel](r, h)
    np.testing.assert_allclose([w(kernel, ri, h) for ri in r], want_w, rtol=0, atol=1e-12 * w0)
    np.testing.assert_allclose([dw(kernel, ri, h) for ri in r], want_dw, rtol=0,
                               atol=1e-12 * w0 / h)


@pytest.mark.parametrize("kernel", ALL)
def test_compact_support_and_smooth_edge(kernel):
    """w and w' vanish at and beyond h (the kernel and its slope are continuous there),
    w'/r is finite at r = 0 (no pair divides by zero), and the kernel decreases."""
    h = 0.5
    w0 = kernel_w0(kernel, h)
    for r in (h, 1.5 * h):
        assert w(kernel, r, h) == 0.0 and dw(kernel, r, h) == 0.0
    assert dw(kernel, h * (1 - 1e-6), h) == pytest.approx(0.0, abs=1e-9 * w0 / h)
    assert np.isfinite(KERNELS[kernel].dw_over_r(0.0, w0, h))
    values = [w(kernel, r, h) for r in np.linspace(0, h, 101)]
    assert np.all(np.diff(values) < 0) and values[0] > 0


def test_the_schema_offers_exactly_the_engine_models():
    """The config schema's kernel and viscous-force choices are the engine's, so a config
    (model and the scheme study) cannot name one the engine lacks, nor miss one it has; the
    defaults are the paper's."""
    schema = yaml.safe_load((Path(__file__).parents[1] / "workflow/schemas/config.schema.yaml")
                            .read_text())
    model = schema["properties"]["model"]["properties"]
    assert model["kernel"]["enum"] == ALL and model["kernel"]["default"] == ALL[0] == "lucy"
    forces = list(VISCOUS_FORCES)
    assert model["viscous_force"]["enum"] == forces
    assert model["viscous_force"]["default"] == forces[0] == "espanol-revenga"
    scheme = schema["properties"]["schemes"]["properties"]["models"]["items"]["properties"]
    assert scheme["kernel"]["enum"] == ALL and scheme["viscous_force"]["enum"] == forces
