"""Write tests/golden/golden.nc: the behaviour the refactors must keep.

N = 16^2; at Ma 0.1 and Ma 3 a relaxation and a 3000-step shear run (records of
20 steps, a_x every 100 steps, one snapshot at the end), through the public API.
The file records the machine that made it (CPU name and features as numba sees
them, numpy and numba versions), so that tests/test_golden.py knows when it can
demand the same bits.

    python -m tests.golden.make_golden      # only when behaviour is meant to change

Made before the refactors of the layout; made again when the list build moved to cells
of rc/2, which sorts the particles in another order: the relaxations took the same
steps and every series agreed with the previous file to 4.8e-12 relative. Made again on
an AMD EPYC (znver3, AVX2) when an integral EOS exponent was raised by products instead of
pow: against a file made there just before, the same relaxation steps, the first records
of the stresses within 1e-13 and every series within 1e-11 of its largest value (a_x,
stored in single precision, 4e-8). Made again there when the pair loop's sums moved into
vector lanes of a fixed order: every trajectory, density and acceleration the same bit for
bit, and only the summed stresses, pressure and dissipation apart, by at most 1.3e-15 of
their largest values. Made again when the passes took the Verlet list's pairs as they are
(those beyond h adding nothing) instead of the pairs inside h: again the same trajectories
bit for bit, and the sums within 7e-16. Made again when the default skin went from 0.1 to
0.05 (the lists are rebuilt, and the particles sorted, at other steps): the same relaxation
steps, every series within 2.1e-11 of its largest value (a_x, single precision, 4e-8).
"""

from pathlib import Path

import numpy as np
import xarray as xr

import sph

PATH = Path(__file__).with_name("golden.nc")
RUNS = {"ma0.1": (0.1, 1e-2), "ma3": (3.0, 1e-3)}  # label: (mach, eta0)
STEPS, SAMPLE_EVERY, ACCEL_EVERY = 3000, 20, 100


def machine() -> dict:
    """What decides the bits of a run: the CPU numba compiles for and the versions."""
    import llvmlite.binding as llvm
    import numba

    return {"cpu_name": llvm.get_host_cpu_name(), "cpu_features": llvm.get_host_cpu_features().flatten(),
            "numpy_version": np.__version__, "numba_version": numba.__version__}


def golden_runs() -> xr.Dataset:
    """States and series of both runs as one dataset (variables prefixed by the run)."""
    out = xr.Dataset()
    for label, (mach, eta0) in RUNS.items():
        state = sph.relax(sph.Params(n_side=16, mach=mach), progress=False)
        series = sph.shear(state, sph.state_params(state, eta0=eta0), steps=STEPS,
                           sample_every=SAMPLE_EVERY, accel_every=ACCEL_EVERY,
                           snapshot_every=STEPS, progress=False)
        for name in ("x", "y", "vx", "vy"):
            out[f"{label}_state_{name}"] = (f"{label}_particle", state[name].values)
        for name in ("P_xy_kin", "P_xy_pot", "P_xy_diss", "pressure", "rho_mean",
                     "kinetic_energy", "dissipation"):
            out[f"{label}_{name}"] = (f"{label}_time", series[name].values)
        out[f"{label}_vx_deviation"] = ((f"{label}_time", "y_slab"), series["vx_deviation"].values)
        out[f"{label}_accel_x"] = (f"{label}_sample", series["accel_x"].values)
        for name in ("x", "y", "cx", "cy", "ax", "ay", "rho"):
            out[f"{label}_snapshot_{name}"] = (f"{label}_particle",
                                              series[f"snapshot_{name}"].values[-1])
        out.attrs[f"{label}_relax_steps"] = int(state.attrs["relax_steps"])
        out.attrs[f"{label}_dt"] = float(series.attrs["dt"])
    return out


if __name__ == "__main__":
    golden = golden_runs()
    golden.attrs.update(machine())
    golden.to_netcdf(PATH)
    print(f"wrote {PATH}: {golden.attrs}")
