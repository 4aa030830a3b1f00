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

The repeat waits only for the quantities the findings read (:data:`NEEDED`; the check
still reports every one), and of those only for the ones the run at dt can carry: a
quantity that drifts there, has no blocking plateau there, or (a viscosity) whose energy
balance is not shown there keeps the point out of every claim that reads it, whatever the
repeat finds (:func:`sph.analysis.gates.reasons`), so deciding its check would change no
verdict. Nor does it wait for a quantity that cannot be decided by the cap: one
whose chance of being decided there, either way, is below ``futility`` (by default
:data:`FUTILITY`; 0 waits to the cap) at two looks in a row, averaged over what its true
difference may be given the repeat so far. This is the predictive power of stochastic
curtailment; the conditional power at today's difference would give up on a quantity for
an early excursion of its difference. The repeat's error at the cap is projected from the records
it keeps now, as 1/sqrt(records). Stopping for futility never says "equivalent", so it
cannot add to the false "equivalent" rate; it gives up, at worst, a decision the cap
would have made (:func:`decidable_by_cap`).
"""

import math
from statistics import NormalDist

import xarray as xr

from ..analysis.findings import claimed_quantities
from ..analysis.gates import STANDS_FOR, reasons
from ..analysis.point import analyse_run
from ..analysis.verdict import z_for_looks
from ..errors import FileContractError, ParameterError, positive_int
from .timestep_check import CHECKED, timestep_check

#: the checked quantities that a finding reads (a_x's PDF, largest value and correlations
#: by its kurtosis): a repeat stops once these are decided
NEEDED = tuple(q for q in CHECKED if q in {STANDS_FOR.get(r, r) for r in claimed_quantities()})
#: by default, a quantity whose predictive chance of a decision at the cap is below this
#: (at two looks in a row) is not waited for
FUTILITY = 0.1

#: attributes in which a repeat and the point it is checked against must agree
SAME = ("mach", "eta0", "seed", "n_side", "kappa", "kernel", "viscous_force", "density",
        "gamma")


def looks_schedule(steps: int, sample_every: int, looks: int) -> int:
    """Steps between the looks of a repeat of at most ``steps`` steps: ``steps`` / ``looks``
    on the sample grid (at least one record)."""
    looks = positive_int("looks", looks)
    return max(sample_every, steps // looks // sample_every * sample_every)


def decidable_by_cap(difference: float, sigma_reference: float, sigma_now: float,
                     shrink: float, margin: float, z: float) -> float:
    """The chance that the check of a quantity is decided at the cap (equivalent or
    different at ``z``), given its ``difference`` now: the repeat's error ``sigma_now``
    falls to ``shrink`` times itself by the cap, that of the run at dt,
    ``sigma_reference``, stays. The predictive chance: averaged over the true difference
    as the repeat so far knows it (normal about ``difference``, sd ``sigma_now``), the
    difference at the cap is normal about ``difference`` with sd
    sigma_now sqrt(1 - shrink^2)."""
    sigma_cap = math.hypot(sigma_reference, shrink * sigma_now)
    spread = sigma_now * math.sqrt(max(1.0 - shrink ** 2, 0.0))
    if spread == 0.0:
        d = abs(difference)
        return float(d + z * sigma_cap <= margin or d - z * sigma_cap > margin)
    cdf = NormalDist(difference, spread).cdf
    inner = margin - z * sigma_cap
    equivalent = cdf(inner) - cdf(-inner) if inner > 0 else 0.0
    outer = margin + z * sigma_cap
    return float(equivalent + cdf(-outer) + 1.0 - cdf(outer))


class EquivalentTo:
    """``stop_when`` of a repeat at dt * dt_factor against ``reference``, the point of the
    run at dt (:func:`sph.analysis.point.analyse_run`), capped at ``cap`` steps: once every
    quantity of :data:`NEEDED` that the run at dt can carry (:attr:`waits_for`) is decided
    at the z of ``looks`` tests, or cannot be by the cap (a chance below ``futility`` of
    being decided there), it returns "equivalent", "different" or "undecidable by the cap:
    <quantities>", each followed by the needed quantities not waited for and why ("nothing
    to wait for" if none is left); None before ``min_steps`` steps or while one may still
    be decided."""

    def __init__(self, reference: xr.Dataset, looks: int, min_steps: int, cap: int,
                 futility: float = FUTILITY, bins: int = 81, span: float = 10.0):
        if reference.attrs.get("sph_kind") != "point" or float(
                reference["dt_factor"].values[0]) != 1.0:
            raise FileContractError("the reference of a repeat is the point of the run at dt "
                                    "(dt_factor 1), from 'sph analyse'")
        self.reference, self.looks = reference, positive_int("looks", looks)
        self.min_steps = positive_int("min_steps", min_steps, minimum=0)
        self.cap = positive_int("steps", cap)
        if not 0.0 <= futility < 1.0:
            raise ParameterError(f"futility = {futility!r}: a chance in [0, 1) (0 waits to "
                                 "the cap)")
        self.futility = float(futility)
        self.bins, self.span = bins, span
        self._last_look = (-1, [])  # (step, futile quantities) of the look before
        run = reference.isel({d: 0 for d in ("mach", "eta0", "dt_factor", "seed")
                              if d in reference.dims})
        #: why the run at dt cannot carry a needed quantity, of each that it cannot
        self.not_carried = {q: ", ".join(r.what for r in found) for q in NEEDED
                            if (found := reasons(run, q, timestep=False))}
        #: the needed quantities the repeat waits for
        self.waits_for = tuple(q for q in NEEDED if q not in self.not_carried)
        self.description = (f"every quantity the findings read ({', '.join(NEEDED)}) that the "
                            f"run at dt can carry decided against it at z = "
                            f"{z_for_looks(self.looks):.3g} ({self.looks} looks), or with a "
                            f"chance below {self.futility:g} of being decided by step "
                            f"{self.cap}, from step {self.min_steps}")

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

    def _check(self, point: xr.Dataset, factor: float) -> xr.Dataset:
        points = xr.combine_by_coords([self.reference, point], join="outer",
                                      compat="no_conflicts", combine_attrs="drop_conflicts")
        return timestep_check(points, dt_factor=factor, looks=self.looks)

    def verdicts(self, series: xr.Dataset) -> xr.Dataset:
        """The time-step check of ``series`` so far against the reference."""
        point = analyse_run(series, bins=self.bins, span=self.span)
        return self._check(point, float(series.attrs["dt_factor"]))

    def _shrink(self, point: xr.Dataset, steps: int) -> float:
        """By how much the repeat's errors fall by the cap: sqrt(steps kept now / at the
        cap), its transient cut where it is now. ``steps``: the repeat's steps so far (the
        series' last step; its ``steps`` attribute is the cap)."""
        cut = float(point["transient_cut_step"].values.ravel()[0])
        return math.sqrt(max(steps - cut, 1.0) / max(self.cap - cut, steps - cut, 1.0))

    def _futile(self, point: xr.Dataset, check: xr.Dataset, name: str,
                steps: int) -> bool:
        one = lambda ds, var: float(ds[var].values.ravel()[0])
        difference = one(point, name) - one(self.reference, name)
        margin = float(check["timestep_margin"].sel(component=name).values.ravel()[0])
        chance = decidable_by_cap(difference, one(self.reference, f"{name}_stderr"),
                                  one(point, f"{name}_stderr"), self._shrink(point, steps),
                                  margin, float(check.attrs["z"]))
        return not chance >= self.futility

    def _open(self, series: xr.Dataset) -> tuple[dict, list, list]:
        """At the end of ``series``: the verdict code of each needed quantity, those still
        undecided, and those of them that cannot be decided by the cap."""
        point = analyse_run(series, bins=self.bins, span=self.span)
        check = self._check(point, float(series.attrs["dt_factor"]))
        codes = {q: int(check["timestep_verdict"].sel(component=q).values.min())
                 for q in self.waits_for}
        open_ = [q for q, code in codes.items() if code == 0]
        steps = int(series["step"].values[-1])
        return codes, open_, [q for q in open_ if self._futile(point, check, q, steps)]

    def _not_waited_for(self) -> str:
        """The stop reason's account of the needed quantities the run at dt cannot carry."""
        if not self.not_carried:
            return ""
        return "; not waited for: " + ", ".join(f"{q} (at dt: {why})"
                                                for q, why in self.not_carried.items())

    def __call__(self, series: xr.Dataset) -> str | None:
        steps = int(series["step"].values[-1])
        if steps < self.min_steps:
            return None
        if not self.waits_for:
            return "nothing to wait for" + self._not_waited_for()
        codes, open_, futile = self._open(series)
        last_look, self._last_look = self._last_look, (steps, futile)
        if len(futile) < len(open_):
            return None
        if futile:
            # given up only when the look before found the same: one look's blocking
            # errors are too noisy to give up on. That look is this run's last call, or,
            # after a resume, the series as it stood then, analysed again
            before = steps - looks_schedule(self.cap, int(series.attrs["sample_every"]),
                                            self.looks)
            if before < self.min_steps:
                return None
            futile_before = (last_look[1] if last_look[0] == before
                             else self._open(head(series, before))[2])
            if not set(futile) <= set(futile_before):
                return None
            return "undecidable by the cap: " + " ".join(futile) + self._not_waited_for()
        return ("equivalent" if all(c == 1 for c in codes.values()) else "different") + \
            self._not_waited_for()


def head(series: xr.Dataset, last_step: int) -> xr.Dataset:
    """``series`` as it stood at step ``last_step``: its records and samples up to then."""
    records = int((series["step"].values <= last_step).sum())
    end = float(series["time"].values[records - 1])
    cut = {"time": slice(0, records), "sample": series["sample_time"].values <= end}
    if "rdf_time" in series.dims:
        cut["rdf_time"] = series["rdf_time"].values <= end
    return series.isel(cut)
