"""SPH under Lees-Edwards shear: the implicit atomistic viscosities of
Ellero, Espanol & Adams, Phys. Rev. E 82, 046702 (2010).

    import sph
    params = sph.Params(mach=0.1, eta0=0.1)
    state = sph.relax(params)
    series = sph.shear(state, params, steps=20_000)
"""

from ._numba_cache import use_fingerprinted_cache

use_fingerprinted_cache()

from .io import FileContractError, read_dataset, write_dataset  # noqa: E402
from .params import ParameterError, Params  # noqa: E402
from .provenance import package_version  # noqa: E402
from .simulate import RelaxationError, SimulationError, relax, shear, state_params  # noqa: E402

__version__ = package_version()

__all__ = ["Params", "ParameterError", "relax", "shear", "state_params", "read_dataset",
           "write_dataset", "FileContractError", "RelaxationError", "SimulationError",
           "__version__"]
