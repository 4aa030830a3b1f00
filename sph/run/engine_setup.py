"""The engine's setup of a run: what an :class:`~sph.engine.integrate.Integrator` needs
of the run's :class:`~sph.run.params.Params`."""

from ..engine.state import Setup
from .params import Params


def engine_setup(params: Params) -> Setup:
    """The model, schemes and skin of ``params``, with the shear rate its boundary imposes
    (0 in a plain periodic box)."""
    return Setup(box_length=params.box_length, shear_rate=params.imposed_shear_rate,
                 h=params.h, mass=params.mass, p0=params.p0, rho0=params.rho0,
                 gamma=params.gamma, eta0=params.eta0, kernel=params.kernel,
                 viscous_force=params.viscous_force, density=params.density,
                 skin=params.skin, dimension=params.dimension)
