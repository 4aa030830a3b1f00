"""The paper's findings (Sec. IV), and the model's own beyond them, as a table of claims.

Each claim is one entry of :data:`CLAIMS`: the paper's words, the Mach number it is read
at, the points it needs (those that *define* it, and the range that *extends* it), its
statistic, the band in which it holds and the quantities it reads. One rule decides
every row (:mod:`sph.analysis.verdict`): agrees when the statistic's interval (+-2
sigma) lies in the band, disagrees when outside, undecided when it straddles an edge.

A point carries a claim only if every quantity the claim reads passes its gates there
(:mod:`sph.analysis.gates`), and only if the claim's verdict there holds on each half of
the kept window as well (a drift the data cannot decide must not carry the claim across
its band's edge). Then:

- a claim over a range (:class:`Everywhere`) disagrees if a point that carries it
  disagrees; agrees if its defining points agree and so do more than half of its points;
  and is undecided otherwise, naming each point that could not tell and why;
- a claim on a feature (:class:`Falls`: a crossing, an onset, a jump) locates it between
  the two neighbouring points that are decided on either side, and judges that bracket
  against the paper's location (the feature lies strictly between its bracketing points);
- every undecided row says what would decide it: a longer run (how many times longer),
  a longer repeat at dt/2, a smaller dt, or nothing (a point with no steady state).

Every number comes from the summary; nothing is typed in but the paper's claims and
the bands that turn a number into a verdict.
"""

import math
from collections.abc import Callable
from dataclasses import dataclass
from functools import cache

import numpy as np
import xarray as xr
from scipy.special import chdtri

from ..data.contract import DRIFTING, MODEL_DEFAULTS, STUDIES
from ..errors import FileContractError
from . import statistics
from .gates import Reason, reasons
from .verdict import AGREES, DISAGREES, UNDECIDED, Z, Band, Verdict, judge, place


@dataclass(frozen=True)
class Finding:
    """One row: the claim, the paper's words, the points it needs, our value, the
    verdict, and for an undecided row what would decide it."""

    claim: str
    paper: str
    points: str
    ours: str
    verdict: str
    decide: str = ""


class At:
    """The values of a dataset at one run: ``at("eta_kin")`` is (value, standard error)."""

    def __init__(self, ds: xr.Dataset, **where):
        self.ds, self.where = ds, where

    def __call__(self, name: str) -> tuple[float, float]:
        value = float(self.ds[name].sel(self.where))
        error = f"{name}_stderr"
        return value, float(self.ds[error].sel(self.where)) if error in self.ds else math.nan

    def moved(self, **where) -> "At":
        return At(self.ds, **{**self.where, **where})

    def on(self, ds: xr.Dataset) -> "At":
        """The same run in another dataset (a half of the window, say)."""
        return At(ds, **self.where)

    @property
    def eta0(self) -> float:
        return float(self.where["eta0"])

    def view(self) -> xr.Dataset:
        return self.ds.sel(self.where)


def halves(ds: xr.Dataset) -> tuple[xr.Dataset, xr.Dataset]:
    """The dataset as its first and second half of the kept window would give it: each
    quantity with a drift d moved by -d/2 and +d/2, its error that of a half (the drift's
    error over sqrt 2); the others unchanged."""
    moved = [q for q in DRIFTING if f"{q}_drift" in ds and q in ds]
    errors = {f"{q}_stderr": ds[f"{q}_drift_stderr"] / math.sqrt(2) for q in moved}
    return tuple(ds.assign({**{q: ds[q] + sign * ds[f"{q}_drift"] for q in moved}, **errors})
                 for sign in (-0.5, 0.5))


def _g(value: float) -> str:
    return f"{value:.3g}"


def _points(values) -> str:
    return ", ".join(f"{v:g}" for v in values)


def _decide(why: list[Reason]) -> str:
    return "; ".join(dict.fromkeys(r.decide for r in why))


def _robust(whole: Verdict, halves_: list[Verdict]) -> Verdict:
    """The verdict on the whole window, undecided if a half decides the other way."""
    if whole.word != UNDECIDED and any(h.word not in (UNDECIDED, whole.word) for h in halves_):
        return Verdict(UNDECIDED, whole.low, whole.high)
    return whole


# statistics: functions of an At, giving (value, sigma)
def ratio(name: str) -> Callable:
    """``name`` / eta0."""
    def statistic(at: At):
        value, error = at(name)
        return value / at.eta0, error / at.eta0
    return statistic


def excess(name: str, over: Callable) -> Callable:
    """``name`` less the larger in magnitude of the statistics ``over`` (names), / eta0."""
    def statistic(at: At):
        value, error = at(name)
        largest = max((at(o) for o in over), key=lambda p: abs(p[0]))
        return (value - abs(largest[0])) / at.eta0, math.hypot(error, largest[1]) / at.eta0
    return statistic


def between_machs(name: str, larger: float, smaller: float) -> Callable:
    """(``name`` at Mach ``larger`` - at Mach ``smaller``) / eta0."""
    def statistic(at: At):
        (a, ea), (b, eb) = at.moved(mach=larger)(name), at.moved(mach=smaller)(name)
        return (a - b) / at.eta0, math.hypot(ea, eb) / at.eta0
    return statistic


def heating_fraction(at: At):
    """d<K>/dt over the power the shear puts in, eta_total shear_rate^2 L^D: 0 in a steady
    state, where the friction takes all of it."""
    a = at.ds.attrs
    power = (at("eta_total")[0] * float(a["shear_rate"]) ** 2
             * float(a["box_length"]) ** int(a.get("dimension", MODEL_DEFAULTS["dimension"])))
    rate, error = at("kinetic_energy_rate")
    return rate / power, error / abs(power)


@cache
def paper_tail_mass(tail=(5.0, 10.0)) -> float:
    """Probability of tail[0] <= |a| / std(a) < tail[1] under the paper's Fig. 2 curve
    (sigma = 1, beta = 0.63, g = 1.56, variance about 8.7), drawn at unit variance."""
    variance = statistics.stretched_moments(statistics.PAPER_BETA, statistics.PAPER_G)[0]
    return statistics.stretched_moments(statistics.PAPER_BETA, statistics.PAPER_G,
                                        sigma=1 / math.sqrt(variance), tail=tail)[1]


def tail_over_paper(at: At):
    """Our probability of 5 <= |a_x| / std < 10 over the paper's curve's."""
    point = at.view()
    centers = point["a_bin"].values
    width = centers[1] - centers[0]
    inside = (np.abs(centers) >= 5) & (np.abs(centers) < 10)
    mass = statistics.tail_mass(centers, point["accel_pdf"].values)
    error = float(np.sqrt(np.sum((point["accel_pdf_stderr"].values[inside] * width) ** 2)))
    return mass / paper_tail_mass(), error / paper_tail_mass()


def largest_over(other_eta0: float) -> Callable:
    """The largest |a_x| of a sample time here over that at ``other_eta0`` (Fig. 4)."""
    def statistic(at: At):
        (a, ea), (b, eb) = at("accel_largest"), at.moved(eta0=other_eta0)("accel_largest")
        return a / b, abs(a / b) * math.hypot(ea / a, eb / b)
    return statistic


def regime(at: At) -> str | None:
    """'kinetic' where eta_kin > eta0 is decided, 'calm' where eta_kin < eta0 is, None
    where it is undecided or eta_kin cannot be trusted there."""
    if reasons(at.view(), "eta_kin"):
        return None
    word = judge(*ratio("eta_kin")(at), Band(1.0, math.inf)).word
    return {AGREES: "kinetic", DISAGREES: "calm"}.get(word)


def tails_band(at: At) -> Band | None:
    """Stretched tails (kurtosis > 3.3) in the kinetic regime, none (< 3.3) outside it."""
    return {"kinetic": Band(3.3, math.inf), "calm": Band(-math.inf, 3.3)}.get(regime(at))


def _grid_has(values, wanted) -> list:
    return [w for w in wanted if not np.any(np.isclose(values, w))]


@dataclass(frozen=True)
class Everywhere:
    """A claim at every point of a range of eta0 (a single eta0 when ``within`` is one
    value): its statistic in its band at each point that can carry it."""

    claim: str
    paper: str
    mach: float
    statistic: Callable
    band: Band | Callable
    reads: tuple[str, ...]
    within: tuple[float, float] = (0.0, math.inf)
    defining: tuple[float, ...] = ()
    machs_read: tuple[float, ...] = ()
    scope: Callable | None = None
    others: tuple[float, ...] = ()  # eta0 the statistic compares with (their gates apply)
    requires: str = ""  # a variable only some runs record (the snapshots' correlations)

    def points_text(self) -> str:
        lo, hi = self.within
        where = (f"eta0 = {lo:g}" if lo == hi else "every eta0" if (lo, hi) == (0.0, math.inf)
                 else f"eta0 <= {hi:g}" if lo == 0 else f"eta0 in [{lo:g}, {hi:g}]")
        defining = self.defining + self.others
        defined = f"; defined by eta0 = {_points(defining)}" if defining else ""
        machs = " and ".join(f"{m:g}" for m in self.machs_read or (self.mach,))
        return f"Ma {machs}, {where}{defined}" + (
            "" if self.scope is None else " where it applies")

    def units(self, ds: xr.Dataset) -> list[At]:
        lo, hi = self.within
        return [At(ds, mach=self.mach, eta0=float(e)) for e in ds["eta0"].values
                if lo * (1 - 1e-9) <= e <= hi * (1 + 1e-9)]

    def missing(self, ds: xr.Dataset) -> str:
        machs = self.machs_read or (self.mach,)
        lacking = _grid_has(ds["mach"].values, machs)
        if lacking:
            return f"needs Ma {_points(lacking)}"
        if not self.units(ds):
            return f"needs {self.points_text()}"
        absent = _grid_has(ds["eta0"].values, self.defining + self.others)
        if absent:
            return f"needs eta0 = {_points(absent)}"
        if self.requires and (self.requires not in ds or np.isnan(
                ds[self.requires].sel(mach=self.mach, eta0=list(self.defining))).any()):
            return f"needs {self.requires} at eta0 = {_points(self.defining)}"
        return ""

    def in_scope(self, ds: xr.Dataset) -> list[At]:
        """The points of the range in the claim's scope, or that may be (undecided)."""
        return [u for u in self.units(ds) if self.scope is None or self.scope(u) is not False]

    def why_not(self, at: At) -> list[Reason]:
        """The gates of the quantities read at every Mach read, and whether the point is
        known to lie in the claim's scope."""
        found = []
        if self.scope is not None and self.scope(at) is None:
            found.append(Reason("its regime (eta_kin against eta0) undecided", "longer runs"))
        for mach in self.machs_read or (self.mach,):
            for q in self.reads:
                found += [Reason(f"{r.what} at Ma {mach:g}" if self.machs_read else r.what,
                                 r.decide) for r in reasons(at.moved(mach=mach).view(), q)]
        for eta0 in self.others:
            for q in self.reads:
                found += [Reason(f"{r.what} at eta0 = {eta0:g}", r.decide)
                          for r in reasons(at.moved(eta0=eta0).view(), q)]
        return found

    def judge_at(self, at: At, views) -> tuple[Verdict | None, str]:
        """The verdict at one point (None: out of scope) and its value as text."""
        band = self.band(at) if callable(self.band) else self.band
        value, sigma = self.statistic(at)
        text = f"{_g(value)} +- {_g(sigma)}"
        if band is None:
            return Verdict(UNDECIDED, math.nan, math.nan), text + " (regime undecided)"
        whole = judge(value, sigma, band)
        halves_ = [judge(*self.statistic(at.on(v)), band) for v in views]
        verdict = _robust(whole, halves_)
        return verdict, text + (" (its halves disagree)" if verdict is not whole else "")

    def evaluate(self, ds: xr.Dataset, views=None) -> Finding:
        """The row on ``ds``; ``views``: its :func:`halves`, if already made."""
        lacking = self.missing(ds)
        if lacking:
            return Finding(self.claim, self.paper, self.points_text(), lacking, "not in this grid")
        views = halves(ds) if views is None else views
        units = self.in_scope(ds)
        if not units:
            return Finding(self.claim, self.paper, self.points_text(),
                           "no point of the grid in its scope", "not in this grid")
        verdicts, values, why = {}, {}, {}
        for at in units:
            blocked = self.why_not(at)
            if blocked:
                why[at.eta0] = blocked
                continue
            verdicts[at.eta0], values[at.eta0] = self.judge_at(at, views)
        return self._combine(units, verdicts, values, why)

    def _combine(self, units, verdicts, values, why) -> Finding:
        band = self.band if isinstance(self.band, Band) else "its band at each point"
        ours = "; ".join(f"eta0 = {e:g}: {v}" for e, v in values.items()) or "no value"
        ours = f"{ours} (band {band})"
        for e, v in verdicts.items():
            if v.word == UNDECIDED:
                straddle = v.why() if not math.isnan(v.low) else "regime undecided"
                why[e] = [Reason(straddle, f"runs {v.longer:.2g}x longer" if math.isfinite(
                    v.longer) else "a smaller error than any run length gives")]
        against = [e for e, v in verdicts.items() if v.word == DISAGREES]
        agree = [e for e, v in verdicts.items() if v.word == AGREES]
        undecided = "; ".join(f"eta0 = {e:g} ({', '.join(r.what for r in rs)})"
                              for e, rs in sorted(why.items()))
        decide = _decide([r for rs in why.values() for r in rs])
        n = len(units)
        if against:
            return Finding(self.claim, self.paper, self.points_text(), ours,
                           f"disagrees at eta0 = {_points(against)}")
        defining_open = [e for e in self.defining if not any(
            np.isclose(e, a) for a in agree)]
        if not defining_open and 2 * len(agree) > n:
            tail = f"; undecided at {undecided}" if undecided else ""
            return Finding(self.claim, self.paper, self.points_text(), ours,
                           f"agrees at {len(agree)} of {n} eta0{tail}")
        if defining_open:
            head = f"undecided: the defining eta0 = {_points(defining_open)} cannot tell"
        else:
            head = f"undecided: decided at only {len(agree)} of {n} eta0"
        return Finding(self.claim, self.paper, self.points_text(), ours,
                       f"{head} ({undecided})" if undecided else head, decide)


@dataclass(frozen=True)
class Steps(Everywhere):
    """A claim on each step between neighbouring points that can carry it (in eta0
    order): its statistic of (the point at the smaller eta0, the one at the larger)."""

    def evaluate(self, ds: xr.Dataset, views=None) -> Finding:
        lacking = self.missing(ds)
        if lacking:
            return Finding(self.claim, self.paper, self.points_text(), lacking, "not in this grid")
        units = self.in_scope(ds)
        if len(units) < 2:
            return Finding(self.claim, self.paper, self.points_text(),
                           "fewer than two points in its scope", "not in this grid")
        why = {u.eta0: self.why_not(u) for u in units}
        kept = [u for u in units if not why[u.eta0]]
        views = halves(ds) if views is None else views
        verdicts, values = {}, {}
        for lower, upper in zip(kept, kept[1:]):
            pair = StepAt(lower, upper)
            verdicts[pair.eta0], values[pair.eta0] = self.judge_at(pair, views)
        return self._combine([StepAt(a, b) for a, b in zip(units, units[1:])], verdicts,
                             values, {e: r for e, r in why.items() if r})


class StepAt(At):
    """Two neighbouring points; its eta0 is their geometric mean (for the text)."""

    def __init__(self, lower: At, upper: At):
        super().__init__(lower.ds, **lower.where)
        self.lower, self.upper = lower, upper

    @property
    def eta0(self) -> float:
        return math.sqrt(self.lower.eta0 * self.upper.eta0)

    def on(self, ds: xr.Dataset) -> "StepAt":
        return StepAt(self.lower.on(ds), self.upper.on(ds))


def step_of(name: str) -> Callable:
    """``name`` at the smaller eta0 less at the larger (in ``name``'s units)."""
    def statistic(pair: StepAt):
        (a, ea), (b, eb) = pair.lower(name), pair.upper(name)
        return a - b, math.hypot(ea, eb)
    return statistic


@dataclass(frozen=True)
class Falls:
    """A feature where a statistic falls through ``threshold`` as eta0 grows: located
    between the largest eta0 decided above and the next decided below, that bracket
    judged against the paper's ``location``. With ``jump`` (statistic of the two
    bracketing points, band, quantities), the jump across the bracket is judged too."""

    claim: str
    paper: str
    mach: float
    statistic: Callable
    threshold: float
    location: Band
    reads: tuple[str, ...]
    jump: tuple | None = None
    needs: tuple[float, ...] = ()  # eta0 without which the location cannot be decided

    def points_text(self) -> str:
        return (f"Ma {self.mach:g}, defined by the two eta0 that bracket it (decided on "
                f"either side of {self.threshold:g}); the other eta0 extend it")

    def evaluate(self, ds: xr.Dataset, views=None) -> Finding:
        claim = Everywhere(self.claim, self.paper, self.mach, self.statistic,
                           Band(self.threshold, math.inf), self.reads)
        lacking = claim.missing(ds)
        eta0 = [u.eta0 for u in claim.units(ds)]
        if lacking or len(eta0) < 2:
            return Finding(self.claim, self.paper, self.points_text(),
                           lacking or "needs two eta0", "not in this grid")
        absent = _grid_has(eta0, self.needs)
        if absent:
            return Finding(self.claim, self.paper, self.points_text(),
                           f"needs eta0 = {_points(absent)}", "not in this grid")
        views = halves(ds) if views is None else views
        side, text, why = {}, [], {}
        for at in claim.units(ds):
            blocked = claim.why_not(at)
            if blocked:
                why[at.eta0] = blocked
                continue
            verdict, value = claim.judge_at(at, views)
            side[at.eta0] = verdict.word
            text.append(f"eta0 = {at.eta0:g}: {value}")
        above = [e for e in eta0 if side.get(e) == AGREES]
        ours = "; ".join(text) + f" (against {self.threshold:g})"
        open_ = "; ".join(f"eta0 = {e:g} ({', '.join(r.what for r in rs)})"
                          for e, rs in why.items())
        decide = _decide([r for rs in why.values() for r in rs]) or "longer runs"
        if not above:
            below_everywhere = all(side.get(e) == DISAGREES for e in eta0)
            return Finding(self.claim, self.paper, self.points_text(), ours,
                           "disagrees: never above" if below_everywhere else
                           "undecided: no eta0 decided above" + (f" ({open_})" if open_ else ""),
                           "" if below_everywhere else decide)
        a = max(above)
        later = [e for e in eta0 if e > a and side.get(e) == DISAGREES]
        if not later:
            last = all(side.get(e) == AGREES for e in eta0 if e >= a)
            return Finding(self.claim, self.paper, self.points_text(), ours,
                           f"disagrees: still above at the largest eta0 = {a:g}" if last
                           and a == max(eta0) else "undecided: not decided below after "
                           f"eta0 = {a:g}" + (f" ({open_})" if open_ else ""),
                           "" if last and a == max(eta0) else decide)
        b = min(later)
        where = place(a * (1 + 1e-9), b * (1 - 1e-9), self.location)
        ours += f"; between eta0 = {a:g} and {b:g}"
        verdicts = [where]
        if self.jump is not None:
            step, band, reads = self.jump
            lower, upper = At(ds, mach=self.mach, eta0=a), At(ds, mach=self.mach, eta0=b)
            blocked = [r for at in (lower, upper) for q in reads for r in reasons(at.view(), q)]
            if blocked:
                return Finding(self.claim, self.paper, self.points_text(), ours,
                               "undecided: the bracketing points cannot carry the jump ("
                               + ", ".join(r.what for r in blocked) + ")", _decide(blocked))
            value, sigma = step(StepAt(lower, upper))
            verdicts.append(judge(value, sigma, band))
            ours += f"; jump {_g(value)} +- {_g(sigma)} (band {band})"
        words = {v.word for v in verdicts}
        location = f"bracket [{a:g}, {b:g}] against eta0 {self.location}"
        if DISAGREES in words:
            return Finding(self.claim, self.paper, self.points_text(), ours,
                           f"disagrees ({location})")
        if words == {AGREES}:
            return Finding(self.claim, self.paper, self.points_text(), ours,
                           f"agrees ({location})")
        gaps = [e for e in eta0 if a < e < b]
        return Finding(self.claim, self.paper, self.points_text(), ours,
                       f"undecided ({location}" + (f"; eta0 = {_points(gaps)} between cannot "
                                                    "tell" if gaps else "") + ")",
                       decide if gaps else "longer runs")


INF = math.inf
LARGE = (1e-2, 1.0)  # the paper's "large input viscosities"
SMALLEST = 1e-5  # the paper's smallest eta0
V = ("eta_kin", "eta_pot", "eta_diss")

#: the claims of Sec. IV, each one entry (:class:`Everywhere`, :class:`Steps`, :class:`Falls`)
CLAIMS = (
    *(Everywhere(f"Ma {m:g}: eta_diss = eta0 over the whole range",
                 "eta_diss is in good agreement with the input value eta0 overall the range "
                 "considered", m, ratio("eta_diss"), Band(0.95, 1.05), ("eta_diss",))
      for m in (0.1, 3.0)),
    *(Everywhere(f"Ma {m:g}: |eta_kin| < 0.1% of eta0 for eta0 in [1e-2, 1]",
                 "the kinetic contribution is very small in magnitude (less than 0.1% of eta0)",
                 m, ratio("eta_kin"), Band(-1e-3, 1e-3), ("eta_kin",), LARGE)
      for m in (0.1, 3.0)),
    Everywhere("Ma 0.1: eta_pot about 10% of eta0 for eta0 in [1e-2, 1]",
               "the potential contribution is not negligible specially at Ma = 0.1 "
               "(about 10% of eta0)", 0.1, ratio("eta_pot"), Band(0.05, 0.2), ("eta_pot",),
               LARGE),
    Everywhere("Ma 3: eta_pot not negligible for eta0 in [1e-2, 1] (above 1% of eta0)",
               "eta_pot is not negligible specially at Ma = 0.1", 3.0, ratio("eta_pot"),
               Band(0.01, INF), ("eta_pot",), LARGE),
    Everywhere("eta_pot smaller at Ma 3 than at Ma 0.1 for eta0 in [1e-2, 1]",
               "not negligible specially at Ma = 0.1", 0.1,
               between_machs("eta_pot", 0.1, 3.0), Band(0.0, INF), ("eta_pot",), LARGE,
               machs_read=(0.1, 3.0)),
    Falls("Ma 0.1: |eta_pot|/eta0 falls through 1 near eta0 = 1e-3 (within a factor 3)",
          "the relative potential contribution increases crossing the constant line equal "
          "to 1 for eta0 = 1e-3 for Ma = 0.1", 0.1,
          lambda at: tuple(abs(x) for x in ratio("eta_pot")(at)), 1.0,
          Band(1e-3 / 3, 3e-3), ("eta_pot",)),
    Falls("Ma 3: |eta_pot|/eta0 falls through 1 near eta0 = 2e-4 (within a factor 3)",
          "crossing the constant line equal to 1 at eta0 = 2e-4 for Ma = 3.0", 3.0,
          lambda at: tuple(abs(x) for x in ratio("eta_pot")(at)), 1.0,
          Band(2e-4 / 3, 6e-4), ("eta_pot",)),
    Everywhere("Ma 3: eta_kin more than 1000 eta0 at eta0 = 1e-4",
               "for eta0 = 1e-4, eta_kin is already more than 1000 times larger than eta0",
               3.0, ratio("eta_kin"), Band(1000.0, INF), ("eta_kin",), (1e-4, 1e-4), (1e-4,)),
    *(Everywhere(f"Ma {m:g}: eta_kin dominates at the smallest eta0 (1e-5)",
                 "in the small viscosity regime, the dominant viscous contribution is purely "
                 "kinetic", m, excess("eta_kin", ("eta_pot", "eta_diss")), Band(0.0, INF), V,
                 (SMALLEST, SMALLEST), (SMALLEST,))
      for m in (0.1, 3.0)),
    Everywhere("the kinetic dominance is more pronounced at Ma 3 (eta_kin larger) for "
               "eta0 <= 1e-4", "the behavior is more pronounced at large Mach number", 3.0,
               between_machs("eta_kin", 3.0, 0.1), Band(0.0, INF), ("eta_kin",), (0.0, 1e-4),
               (1e-4,), machs_read=(0.1, 3.0)),
    Falls("Ma 3: the kinetic regime (eta_kin > eta0) reaches eta0 = 1e-4 and not 2e-4",
          "this kinetic regime develops approximately for eta0 <= 1e-4 (Fig. 4: 1e-4 above "
          "the transition, 2e-4 below it)", 3.0, ratio("eta_kin"), 1.0, Band(1e-4, 2e-4),
          ("eta_kin",), needs=(1e-4, 2e-4)),
    Falls("Ma 3: <rho> jumps (by more than 0.05 rho0) where the kinetic regime sets in, "
          "between eta0 = 1e-4 and 2e-4",
          "corresponds to a sort of phase-transition in the average fluid density", 3.0,
          ratio("eta_kin"), 1.0, Band(1e-4, 2e-4), ("eta_kin",),
          jump=(step_of("rho_mean"), Band(0.05, INF), ("rho_mean",)), needs=(1e-4, 2e-4)),
    Steps("Ma 0.1: no transition in <rho> (no step between neighbouring eta0 above "
          "0.05 rho0)", "(a transition in the density at Ma = 3 only, Fig. 1 bottom)", 0.1,
          step_of("rho_mean"), Band(-0.05, 0.05), ("rho_mean",)),
    Everywhere("Ma 3: stretched tails in the PDF of a_x (kurtosis > 3.3) in the kinetic "
               "regime, none outside it", "non-Gaussian acceleration tails were exclusively "
               "observed in the kinetic regime at Ma = 3", 3.0,
               lambda at: at("accel_kurtosis"), tails_band, ("accel_kurtosis", "eta_kin")),
    Everywhere("Ma 0.1: no stretched tails in the PDF of a_x (kurtosis < 3.3)",
               "exclusively observed in the kinetic regime at Ma = 3", 0.1,
               lambda at: at("accel_kurtosis"), Band(-INF, 3.3), ("accel_kurtosis",)),
    Steps("Ma 3: the kurtosis of a_x rises with 1/eta0 in the kinetic regime",
          "Fig. 3: kurtosis of the distribution plotted vs 1/eta0", 3.0,
          step_of("accel_kurtosis"), Band(0.0, INF), ("accel_kurtosis", "eta_kin"),
          scope=lambda at: None if regime(at) is None else regime(at) == "kinetic"),
    Everywhere("Ma 3: the tail of the a_x PDF at eta0 = 1e-5 as the paper's stretched "
               "exponential (mass at 5-10 sigma within a factor 3)",
               "P(a) = exp(-a^2 / ((1 + |a beta / sigma|^g) sigma^2)), beta = 0.63, "
               "g = 1.56 (Fig. 2, the smallest viscosity)", 3.0, tail_over_paper,
               Band(1 / 3, 3.0), ("accel_pdf",), (SMALLEST, SMALLEST), (SMALLEST,)),
    Everywhere("Ma 3: the largest |a_x| at eta0 = 1e-4 about 40 times that at 2e-4 "
               "(within a factor 3)", "high-acceleration events ... reach maximal magnitudes "
               "up to 40 times larger (Fig. 4)", 3.0, largest_over(2e-4), Band(40 / 3, 120.0),
               ("accel_largest",), (1e-4, 1e-4), (1e-4,), others=(2e-4,)),
    Everywhere("Ma 3, eta0 = 1e-4: |a| goes with the density (Spearman r > 0.3 over the "
               "particles of a snapshot)", "strong correlation was found between a and the "
               "density field", 3.0, lambda at: at("accel_rho_correlation"), Band(0.3, 1.0),
               ("accel_rho_correlation",), (1e-4, 1e-4), (1e-4,),
               requires="accel_rho_correlation"),
    Everywhere("Ma 3, eta0 = 1e-4: |a| does not go with the vorticity (|Spearman r| < 0.3)",
               "we have tried to correlate a(x, y) with the vorticity field ... but without "
               "success", 3.0, lambda at: at("accel_vorticity_correlation"), Band(-0.3, 0.3),
               ("accel_vorticity_correlation",), (1e-4, 1e-4), (1e-4,),
               requires="accel_vorticity_correlation"),
    *(Everywhere(f"Ma {m:g}: the velocity PDF is Gaussian (c_x kurtosis in [2.7, 3.3]) in the "
                 "kinetic regime", "we did not observe relevant deviations from Gaussian "
                 "behavior (the velocity statistics, against the accelerations' tails)", m,
                 lambda at: at("velocity_kurtosis"), Band(2.7, 3.3),
                 ("velocity_kurtosis", "eta_kin"),
                 scope=lambda at: None if regime(at) is None else regime(at) == "kinetic")
      for m in (0.1, 3.0)),
    *(Everywhere(f"beyond the paper, Ma {m:g}: the velocity PDF outside the kinetic regime is "
                 "Gaussian (c_x kurtosis in [2.7, 3.3])", "(the paper scopes it to the "
                 "kinetic regime)", m, lambda at: at("velocity_kurtosis"), Band(2.7, 3.3),
                 ("velocity_kurtosis", "eta_kin"),
                 scope=lambda at: None if regime(at) is None else regime(at) == "calm")
      for m in (0.1, 3.0)),
    *(Everywhere(f"beyond the paper, Ma {m:g}: eta_diss = eta0 (rho0 / <rho>)^2 outside the "
                 "kinetic regime (within 3%)", "(the Eq. 5 force divides by rho_i rho_j)", m,
                 lambda at: _density_scaled(at), Band(0.97, 1.03), ("eta_diss", "rho_mean"),
                 scope=lambda at: None if regime(at) is None else regime(at) == "calm")
      for m in (0.1, 3.0)),
    Everywhere("beyond the paper, Ma 0.1: eta0 <= 3e-5 heats without a steady state (more "
               "than 1% of the shear's power stays as peculiar kinetic energy)",
               "(the paper reports steady states)", 0.1, heating_fraction, Band(0.01, INF),
               ("kinetic_energy_rate",), (0.0, 3e-5), (SMALLEST,)),
)


def _density_scaled(at: At):
    """eta_diss <rho>^2 / (rho0^2 eta0): 1 where the Eq. (5) friction alone sets it."""
    value, error = ratio("eta_diss")(at)
    scale = (at("rho_mean")[0] / float(at.ds.attrs["rho0"])) ** 2
    return value * scale, error * scale


def claimed_quantities() -> set[str]:
    """The quantities the claims read, those that only some runs record (a claim's
    ``requires``) aside."""
    optional = {getattr(claim, "requires", "") for claim in CLAIMS}
    read = {q for claim in CLAIMS
            for q in (*claim.reads, *(getattr(claim, "jump", None) or ((), (), ()))[2])}
    return read - optional


def read_by_claims() -> list[str]:
    """The variables of a summary that the claims read: each quantity and its standard
    error, and for a quantity that may drift its drift and the drift's error (the halves
    of the window)."""
    read = claimed_quantities()
    return sorted({*read, *(f"{q}_stderr" for q in read),
                   *(f"{q}_{v}" for q in read & set(DRIFTING) for v in ("drift", "drift_stderr"))})


def paper_findings(summary: xr.Dataset) -> list[Finding]:
    """Every claim of :data:`CLAIMS` and the replica check, judged on ``summary``; a
    summary without a variable that the claims read is refused, naming it."""
    lacking = [name for name in read_by_claims() if name not in summary]
    if lacking:
        raise FileContractError(f"a summary without {', '.join(lacking)}, which the findings "
                                "read (an older version's? make it again)")
    views = halves(summary)
    return [claim.evaluate(summary, views) for claim in CLAIMS] + [replica_finding(summary)]


#: honest errors: the true ratio of the replicas' spread to the blocking errors within
#: a factor 2 of 1
REPLICA_BAND = Band(0.5, 2.0)
#: the chi-square interval matching Z standard errors (two-sided 95.4%)
ALPHA = math.erfc(Z / math.sqrt(2))


def _ratio_interval(ratio: float, dof: int) -> tuple[float, float]:
    """Interval of the true sd / se given the observed ``ratio`` on ``dof`` degrees of
    freedom: dof r^2 / rho^2 is chi-square with dof degrees of freedom."""
    return (ratio * math.sqrt(dof / chdtri(dof, ALPHA / 2)),
            ratio * math.sqrt(dof / chdtri(dof, 1 - ALPHA / 2)))


def replica_finding(summary: xr.Dataset) -> Finding:
    """Beyond the paper: the blocking errors are honest if the spread of independent
    replicas matches them. Per viscosity, pooled over the points with at least 2
    trusted replicas (those that blew up, broke the energy balance or drift are left
    out by the summary): sum (n - 1) sd^2 / se^2 is chi-square with sum (n - 1) degrees
    of freedom; its interval for the true ratio must lie in :data:`REPLICA_BAND`."""
    claim = "beyond the paper: the blocking errors match the spread of independent replicas"
    paper = "(the paper gives no error bars)"
    points = "every (Mach, eta0) with at least 2 trusted replicas"
    if "replica_count" not in summary or not (summary["replica_count"] >= 2).any():
        return Finding(claim, paper, points, "needs a point with trusted replicas: make "
                       "studies (config/replicas.yaml), or the config key replicas",
                       "not in this grid")
    n = summary["replica_count"].values
    dof = int(np.sum(np.where(n >= 2, n - 1, 0)))
    verdicts, parts = [], []
    for c in ("eta_kin", "eta_pot", "eta_diss", "eta_total"):
        r2 = (summary[f"{c}_replica_sd"] / summary[f"{c}_run_stderr"]) ** 2
        pooled = math.sqrt(float(np.nansum(np.where(n >= 2, (n - 1) * r2.values, 0))) / dof)
        low, high = _ratio_interval(pooled, dof)
        verdicts.append(place(low, high, REPLICA_BAND))
        parts.append(f"{c} {pooled:.2f} [{low:.2f}, {high:.2f}]")
    ours = (f"replica sd / blocking error, pooled over {dof} degrees of freedom, with its "
            f"interval: {'; '.join(parts)} (band {REPLICA_BAND})")
    words = {v.word for v in verdicts}
    if DISAGREES in words:
        return Finding(claim, paper, points, ours, "disagrees")
    if words == {AGREES}:
        return Finding(claim, paper, points, ours, "agrees")
    need = next((k for k in range(dof + 1, 2001) if all(
        place(*_ratio_interval(float(p.split()[1]), k), REPLICA_BAND).word == AGREES
        for p in parts)), None)
    return Finding(claim, paper, points, ours, "undecided",
                   f"about {need - dof} more replica runs" if need else "many more replicas")


def study_findings(study: xr.Dataset, over: str) -> list[Finding]:
    """The paper's claims about the resolution against a study over ``over`` (dims
    ``over``, mach, eta0; :data:`STUDIES`): eta_diss does not depend on it (its values
    within 5% of eta0 of each other); for eta0 in [1e-2, 1], eta_kin stays below 0.1% of
    eta0 at each value ("very weakly dependent on both N and the number of neighbours");
    over kappa, eta_pot falls as h grows (by more than 2% of eta0 from the smallest
    kappa to the largest). A run that cannot carry a quantity (:mod:`sph.analysis.gates`)
    leaves the claims on it undecided."""
    if over not in ("kappa", "n_side"):  # the paper says nothing of other SPH schemes
        raise ValueError(f"over = {over!r}: the paper's claims are over one of kappa, n_side")
    label = STUDIES[over].label
    named = label.split(" ")[0]
    values = study[over].values
    claims = study_claims(over)
    out = []
    for mach in study["mach"].values:
        for eta0 in study["eta0"].values:
            where = {"mach": float(mach), "eta0": float(eta0)}
            runs = [At(study, **{over: v}, **where) for v in values]
            text = f"Ma {mach:g}, eta0 = {eta0:g}"
            points = f"{text}, every {named} of the study ({_points(values)})"

            def rows(name, statistic, band, reads, claim, paper):
                blocked = [(float(r.where[over]), x) for r in runs for q in reads
                           for x in reasons(r.view(), q)]
                value, sigma = statistic()
                verdict = judge(value, sigma, band)
                ours = f"{name} {_g(value)} +- {_g(sigma)} (band {band})"
                if blocked:
                    return Finding(claim, paper, points, ours, "undecided (" + "; ".join(
                        f"{named} = {v:g}: {x.what}" for v, x in blocked) + ")",
                        _decide([x for _, x in blocked]))
                return Finding(claim, paper, points, ours, verdict.word,
                               f"runs {verdict.longer:.2g}x longer"
                               if verdict.word == UNDECIDED else "")

            def spread(runs=runs):
                vals = [r("eta_diss") for r in runs]
                hi = max(vals, key=lambda p: p[0])
                lo = min(vals, key=lambda p: p[0])
                return (hi[0] - lo[0]) / eta0, math.hypot(hi[1], lo[1]) / eta0
            if over == "kappa":
                def drop(runs=runs):
                    (a, ea), (b, eb) = runs[0]("eta_pot"), runs[-1]("eta_pot")
                    return (a - b) / eta0, math.hypot(ea, eb) / eta0
                out.append(rows("eta_pot drop / eta0", drop, Band(0.02, INF), ("eta_pot",),
                                f"{text}: {claims['eta_pot']}",
                                "eta_pot decreases when increasing the overlap"))
            out.append(rows("eta_diss spread / eta0", spread, Band(-INF, 0.05), ("eta_diss",),
                            f"{text}: {claims['eta_diss']}",
                            "whereas eta_diss ... (independent of the resolution)"))
            if LARGE[0] - 1e-12 <= eta0 <= LARGE[1] + 1e-12:
                def largest(runs=runs):
                    vals = [ratio("eta_kin")(r) for r in runs]
                    return max(vals, key=lambda p: abs(p[0]) + Z * p[1])
                out.append(rows("|eta_kin|/eta0 (the largest)", largest, Band(-1e-3, 1e-3),
                                ("eta_kin",), f"{text}: {claims['eta_kin']}",
                                "very weakly dependent on both N and the number of neighbors"))
    return out


#: the config that runs each study, by what it varies
STUDY_CONFIGS = {"kappa": "config/kappa.yaml", "n_side": "config/size.yaml"}


def study_claims(over: str) -> dict[str, str]:
    """The claims of a study over ``over`` (before the point they are read at), by the
    viscosity each reads."""
    label = STUDIES[over].label
    claims = {"eta_diss": f"eta_diss independent of {label}",
              "eta_kin": f"eta_kin below 0.1% of eta0 at every {label}"}
    if over == "kappa":
        claims = {"eta_pot": f"eta_pot falls as {label} grows", **claims}
    return claims


def absent_study(over: str) -> list[Finding]:
    """The rows of a study that was not run: "not in this grid", and how to run it."""
    return [Finding(claim, "(Sec. IV, on the resolution)", f"a study over {over}",
                    f"needs the study: make studies ({STUDY_CONFIGS[over]})", "not in this grid")
            for claim in study_claims(over).values()]


def tally(findings: list[Finding]) -> str:
    """How many rows agree, disagree, are undecided and are not in this grid."""
    counts = {w: sum(x.verdict.startswith(w) for x in findings)
              for w in ("agrees", "disagrees", "undecided", "not in this grid")}
    return ", ".join(f"{n} {w}" for w, n in counts.items())


#: the columns of a findings table
COLUMNS = ("claim", "the paper says", "points", "we measure", "verdict", "what would decide it")


def _cells(x: Finding) -> tuple[str, ...]:
    return x.claim, x.paper, x.points, x.ours, x.verdict, x.decide


def findings_markdown(findings: list[Finding], title: str, footer: str = "") -> str:
    """The table as Markdown (a pipe table), for the docs."""
    def row(cells) -> str:
        return "| " + " | ".join(c.replace("|", "\\|").replace("\n", " ") for c in cells) + " |"

    lines = [f"## {title}", "", tally(findings), "", row(COLUMNS),
             "|" + "---|" * len(COLUMNS), *(row(_cells(x)) for x in findings)]
    return "\n".join(lines + (["", footer] if footer else [])) + "\n"


def findings_html(findings: list[Finding], title: str, footer: str = "") -> str:
    """A self-contained HTML table, for the report."""
    from html import escape

    def css(verdict: str) -> str:
        return next((c for word, c in (("agrees", "ok"), ("undecided", "undecided"),
                                       ("not in", "undecided")) if verdict.startswith(word)), "bad")

    rows = "".join("<tr>" + "".join(f"<td>{escape(c)}</td>" for c in _cells(x)[:4]) +
                   f"<td class='{css(x.verdict)}'>{escape(x.verdict)}</td>"
                   f"<td>{escape(x.decide)}</td></tr>" for x in findings)
    return ("<!DOCTYPE html><html><head><meta charset='utf-8'><title>" + escape(title) +
            "</title><style>td,th{border:1px solid #999;padding:4px;vertical-align:top}"
            "table{border-collapse:collapse}.ok{color:#070}.bad{color:#b00}"
            ".undecided{color:#a60}</style></head><body><h2>" + escape(title) +
            "</h2><p>" + escape(tally(findings)) + "</p><table><tr>" +
            "".join(f"<th>{c}</th>" for c in COLUMNS) + "</tr>" + rows + "</table>" +
            (f"<p>{escape(footer)}</p>" if footer else "") + "</body></html>\n")
