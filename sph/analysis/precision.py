"""Runs to a target precision: the test that stops a sheared run early.

A run to a target precision (``sph shear-to-precision``, or :func:`sph.run.shear.shear`
with ``stop_when=PreciseEnough(target)``) is tested every ``check_every`` steps and
stops once its viscosities are as precise as asked, with ``steps`` as the cap. The test
is the analysis's own (:func:`sph.analysis.point.viscosities`): the transient cut, then
for eta_kin, eta_pot, eta_diss and eta_total a standard error from blocking that found
a plateau (without one it is only a lower bound) and at most ``target`` |eta_total|,
and a stationary kept window.
"""

import math

import xarray as xr

from ..errors import ParameterError
from .point import viscosities


def precision(series: xr.Dataset) -> tuple[float, bool]:
    """(the largest standard error of eta_kin, eta_pot, eta_diss and eta_total over
    |eta_total|, and whether it can be trusted: blocking found a plateau for every one
    and the kept window is stationary) of a series so far."""
    window = viscosities(series)
    stderr = max(e.stderr for e in window.eta.values())
    largest = stderr / window.scale if window.scale > 0 else math.inf
    trusted = window.stationary and all(e.plateau for e in window.eta.values())
    return float(largest), bool(trusted and math.isfinite(largest))


class PreciseEnough:
    """``stop_when`` of a run to ``target`` (a fraction of |eta_total| in (0, 1)): returns
    "precision" once :func:`precision` is trusted and at most ``target``, else None."""

    def __init__(self, target: float):
        if not (isinstance(target, int | float) and not isinstance(target, bool)
                and 0 < target < 1):
            raise ParameterError(f"target_stderr = {target!r} is not allowed: a fraction of "
                                 "|eta_total| in (0, 1)")
        self.target = float(target)
        self.description = (f"every eta's standard error <= {self.target:g} |eta_total| "
                            "(blocking with a plateau), kept window stationary")

    def __call__(self, series: xr.Dataset) -> str | None:
        largest, trusted = precision(series)
        return "precision" if trusted and largest <= self.target else None
