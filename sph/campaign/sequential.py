"""The time-step check's repeat as a sequential equivalence test.

The paper's runs were "repeated with reduced time steps showing identical results"; it
names no length for the repeat. So the run at dt * dt_factor, which continues from the
end of the run at dt, looks at itself every ``check_every`` steps from ``min_steps`` on:
it analyses its series so far (:func:`sph.analysis.point.analyse_run`) and runs the
time-step check against the point of the run at dt
(:func:`sph.campaign.timestep_check.timestep_check`). It stops once every checked
quantity is decided, equivalent or different within its margin, and else runs to its
cap, ``steps``.

Repeated looks would inflate the chance of a false "equivalent" if each used z = 2. Each
of the at most ``looks`` tests uses z = :func:`sph.analysis.verdict.z_for_looks`
(``looks``) instead (Bonferroni: 2.84 for 10 looks), and so does the final check of the
workflow, so that the chance of calling a difference on the margin "equivalent" at any
look is at most that of one test at z = 2, 2.3% per side, whatever the correlation
between the looks. ``min_steps`` lets the repeat cut its own transient and reach a
blocking plateau: a quantity without a plateau, or that drifts, stays undecided (the
check's own gates), so a look never decides on a window too short to measure it.
"""

import xarray as xr

from ..analysis.point import analyse_run
from ..analysis.verdict import z_for_looks
from ..errors import FileContractError, ParameterError, positive_int
from .timestep_check import timestep_check

#: attributes in which a repeat and the point it is checked against must agree
SAME = ("mach", "eta0", "seed", "n_side", "kappa", "kernel", "viscous_force", "density",
        "gamma")


def looks_schedule(steps: int, sample_every: int, looks: int) -> int:
    """Steps between the looks of a repeat of at most ``steps`` steps: ``steps`` / ``looks``
    on the sample grid (at least one record)."""
    looks = positive_int("looks", looks)
    return max(sample_every, steps // looks // sample_every * sample_every)


class EquivalentTo:
    """``stop_when`` of a repeat at dt * dt_factor against ``reference``, the point of the
    run at dt (:func:`sph.analysis.point.analyse_run`): returns "equivalent" or
    "different" once every checked quantity is decided at the z of ``looks`` tests, None
    before ``min_steps`` steps or while one is undecided."""

    def __init__(self, reference: xr.Dataset, looks: int, min_steps: int, bins: int = 81,
                 span: float = 10.0):
        if reference.attrs.get("sph_kind") != "point" or float(
                reference["dt_factor"].values[0]) != 1.0:
            raise FileContractError("the reference of a repeat is the point of the run at dt "
                                    "(dt_factor 1), from 'sph analyse'")
        self.reference, self.looks = reference, positive_int("looks", looks)
        self.min_steps = positive_int("min_steps", min_steps, minimum=0)
        self.bins, self.span = bins, span
        self.description = (f"every quantity of the time-step check decided against the run "
                            f"at dt, at z = {z_for_looks(self.looks):.3g} ({self.looks} looks), "
                            f"from step {self.min_steps}")

    def check_against(self, attrs: dict) -> None:
        """Refuse a repeat whose point is not the reference's, naming what differs."""
        ref = {"mach": float(self.reference["mach"].values[0]),
               "eta0": float(self.reference["eta0"].values[0]),
               "seed": int(self.reference["seed"].values[0]), **self.reference.attrs}
        for name in SAME:
            if name in attrs and name in ref and str(attrs[name]) != str(ref[name]) and not (
                    isinstance(ref[name], float) and float(attrs[name]) == ref[name]):
                raise ParameterError(f"--reference: its {name} = {ref[name]} is not this "
                                     f"run's {name} = {attrs[name]}: give the point of the "
                                     "run at dt of the same point")

    def verdicts(self, series: xr.Dataset) -> xr.Dataset:
        """The time-step check of ``series`` so far against the reference."""
        point = analyse_run(series, bins=self.bins, span=self.span)
        points = xr.combine_by_coords([self.reference, point], join="outer",
                                      compat="no_conflicts", combine_attrs="drop_conflicts")
        factor = float(series.attrs["dt_factor"])
        return timestep_check(points, dt_factor=factor, looks=self.looks)

    def __call__(self, series: xr.Dataset) -> str | None:
        if int(series["step"].values[-1]) < self.min_steps:
            return None
        codes = self.verdicts(series)["timestep_verdict"].values
        if (codes == 0).any():
            return None
        return "equivalent" if (codes == 1).all() else "different"
