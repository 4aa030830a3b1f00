"""Refactors keep behaviour: the golden runs (tests/golden/make_golden.py) again.

On the machine that made the file (same CPU name and features as numba sees them,
same numpy and numba) every number must be the same bit for bit. Elsewhere the
compiler may contract or vectorise differently, and a round-off difference grows in a
chaotic flow; so the relaxations must take the same steps and every series and field
must lie within TOLERANCE of its largest |value| (float32 ones within that of single
precision). Why that tolerance: a change of summation order (a round-off perturbation
at 1e-16) moved these 3000-step series by at most 2.1e-11 of their largest values, and
the single-precision a_x by 4e-8; the file made on a znver3 CPU is reproduced bit for
bit on a znver4 one. 1e-9 leaves a factor 50 over the measured growth of round-off, and
any change of the physics (a parameter moved by 1e-6 of itself, say) moves them more.
"""

import numpy as np
import pytest
import xarray as xr

from .golden import make_golden

#: largest difference off the home machine, as a fraction of a variable's largest |value|
TOLERANCE = {np.dtype(np.float64): 1e-9, np.dtype(np.float32): 1e-6}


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
    assert set(now.data_vars) == set(golden.data_vars)
    for name in golden.data_vars:
        expected, found = golden[name].values, now[name].values
        if same_machine(golden):
            np.testing.assert_array_equal(found, expected, err_msg=name)
            continue
        scale = float(np.max(np.abs(expected))) or 1.0
        worst = float(np.max(np.abs(found.astype(float) - expected.astype(float)))) / scale
        assert worst <= TOLERANCE[expected.dtype], (name, worst)
