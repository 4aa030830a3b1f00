"""Refactors keep behaviour: the golden runs (tests/golden/make_golden.py) again.

On the machine that made the file (same CPU name and features as numba sees them,
same numpy and numba) every number must be the same bit for bit. Elsewhere the
compiler may contract or vectorise differently, and round-off differences grow in
a chaotic flow, so only what round-off cannot have moved far is compared: the
relaxations' step counts exactly and the first record of each shear run (20 steps
from the relaxed state) to 1e-6 relative.
"""

import numpy as np
import pytest
import xarray as xr

from .golden import make_golden


@pytest.fixture(scope="module")
def golden():
    with xr.open_dataset(make_golden.PATH) as ds:
        return ds.load()


@pytest.fixture(scope="module")
def now():
    return make_golden.golden_runs()


def same_machine(golden) -> bool:
    here = make_golden.machine()
    return all(str(golden.attrs[k]) == str(v) for k, v in here.items())


def test_golden_runs_are_reproduced(golden, now):
    for label in make_golden.RUNS:
        assert now.attrs[f"{label}_relax_steps"] == golden.attrs[f"{label}_relax_steps"]
        assert now.attrs[f"{label}_dt"] == golden.attrs[f"{label}_dt"]
    if same_machine(golden):
        for name in golden.data_vars:
            np.testing.assert_array_equal(now[name].values, golden[name].values, err_msg=name)
        return
    for label in make_golden.RUNS:
        for name in ("P_xy_kin", "P_xy_pot", "P_xy_diss", "rho_mean", "dissipation"):
            np.testing.assert_allclose(now[f"{label}_{name}"].values[0],
                                       golden[f"{label}_{name}"].values[0], rtol=1e-6,
                                       err_msg=f"{label}_{name}")
