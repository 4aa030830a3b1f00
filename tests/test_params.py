"""Parameter validation and the choice of the time step."""

import pytest

import sph
from sph.run.timestep import choose_time_step


@pytest.mark.parametrize("field, value, words", [
    ("n_side", 3, "n_side = 3"),
    ("n_side", 8.5, "n_side = 8.5"),
    ("kappa", 0.9, "kappa = 0.9"),
    ("kappa", 20.0, "kappa = 20.0"),
    ("eta0", 0.0, "eta0 = 0.0"),
    ("eta0", -1e-3, "eta0 = -0.001"),
    ("mach", 0.0, "mach = 0.0"),
    ("mach", float("nan"), "mach = nan"),
    ("dt", -1.0, "dt = -1.0"),
    ("gamma", 0.5, "gamma = 0.5"),
    ("skin", 2.0, "skin = 2.0"),
    ("kernel", "gauss", "kernel = 'gauss'"),
    ("kernel", 3, "kernel = 3"),
    ("viscous_force", "dpd", "viscous_force = 'dpd'"),
])
def test_bad_parameter_is_named_with_value_and_rule(field, value, words):
    with pytest.raises(sph.ParameterError, match="not allowed") as err:
        sph.Params(**{field: value})
    assert words in str(err.value)


def test_derived_quantities_of_the_paper_model():
    """L = rho0 = shear_rate = 1, N = 32^2, kappa = 3: h = 3/32, m = 1/N,
    Ma 0.1 -> c_s = 10 and Ma 3 -> c_s = 1/3 (Sec. IV)."""
    p = sph.Params()
    assert (p.n_particles, p.h, p.mass, p.c_s) == (1024, 3 / 32, 1 / 1024, pytest.approx(10.0))
    assert p.replace(mach=3.0).c_s == pytest.approx(1 / 3)
    assert p.p0 == pytest.approx(p.c_s**2 / 7)


def test_paper_time_steps_and_the_viscous_limit():
    """The paper's dt at Ma 0.1 and 3; where it exceeds the viscous limit
    (Ma 3 at large eta0) the limit is used, and the source says why."""
    assert choose_time_step(sph.Params(mach=0.1, eta0=1e-3)).dt == 2.3e-4
    assert choose_time_step(sph.Params(mach=3.0, eta0=1e-3)).dt == 2.3e-3
    big = choose_time_step(sph.Params(mach=3.0, eta0=1.0))
    assert big.dt == pytest.approx(big.limit_viscous) and big.dt < 2.3e-3
    assert "viscous limit" in big.source
    half = choose_time_step(sph.Params(mach=0.1, eta0=1e-3), factor=0.5)
    assert half.dt == pytest.approx(1.15e-4)


def test_time_step_rule_off_the_paper_grid():
    """Elsewhere, a Courant number 0.025 on max(c_s, shear_rate L): the rule
    that reproduces the paper's two values to 2%."""
    for mach, paper in ((0.1, 2.3e-4), (3.0, 2.3e-3)):
        p = sph.Params(n_side=64, kappa=6, mach=mach, eta0=1e-4)  # same h, off the paper's N
        assert choose_time_step(p).dt == pytest.approx(paper, rel=0.02)
