"""SPH under Lees-Edwards shear: the implicit atomistic viscosities of
Ellero, Espanol & Adams, Phys. Rev. E 82, 046702 (2010).

    import sph
    params = sph.Params(mach=0.1, eta0=0.1)
    state = sph.relax(params)
    series = sph.shear(state, params, steps=20_000)

Layers, each importing only those below it: :mod:`sph.engine` (numerics),
:mod:`sph.data` (the file contract, netCDF, provenance), :mod:`sph.run` (the
drivers), :mod:`sph.analysis`, :mod:`sph.campaign`, :mod:`sph.cli`. The names
below are loaded on first use, so that importing one layer does not load the others.
"""

import importlib

#: public name -> module that defines it
_EXPORTS = {
    "Params": "sph.run.params", "relax": "sph.run.relax", "state_params": "sph.run.relax",
    "shear": "sph.run.shear", "read_dataset": "sph.data.netcdf",
    "write_dataset": "sph.data.netcdf", "ParameterError": "sph.errors",
    "FileContractError": "sph.errors", "RelaxationError": "sph.errors",
    "SimulationError": "sph.errors", "__version__": "sph.data.provenance",
}
__all__ = list(_EXPORTS)


def __getattr__(name: str):
    if name not in _EXPORTS:
        raise AttributeError(f"module 'sph' has no attribute {name!r}")
    module = importlib.import_module(_EXPORTS[name])
    return module.package_version() if name == "__version__" else getattr(module, name)
