"""The one verdict rule, for every gate and every finding: a band against an interval.

A claim holds in a *band* of its statistic (an interval, one- or two-sided). The
statistic carries a confidence interval, value +- Z sigma (or an interval of its own,
such as a chi-square interval or the bracket of grid points around a crossing). Then

- **agrees** when the interval lies inside the band,
- **disagrees** when it lies wholly outside,
- **undecided** when it straddles an edge. The verdict names that edge and how many
  times longer the runs would have to be to clear it if the value stayed where it is
  (sigma ~ 1/sqrt(T), so (Z sigma / |value - edge|)^2 times).

So "agrees" is said only where the data could have said "disagrees". The time-step
check and stationarity are the same rule on a difference, with a band of +-margin
(an equivalence test, TOST-like at Z = 2): :func:`equivalent`. The margins of each
quantity are :data:`MARGINS`.
"""

import math
from dataclasses import dataclass

from statistics import NormalDist

#: half-width of a confidence interval in standard errors (two-sided 95.4%; each
#: one-sided edge 97.7%, so an equivalence test at Z is at the 2.3% level)
Z = 2.0

AGREES, UNDECIDED, DISAGREES = "agrees", "undecided", "disagrees"
#: verdicts as stored in files (CF flag_values): 1 agrees, 0 undecided, -1 disagrees
CODE = {AGREES: 1, UNDECIDED: 0, DISAGREES: -1}
WORD = {code: word for word, code in CODE.items()}


@dataclass(frozen=True)
class Band:
    """Where a claim holds: low <= statistic <= high (an edge may be infinite)."""

    low: float = -math.inf
    high: float = math.inf

    def __str__(self) -> str:
        if math.isinf(self.low):
            return f"< {self.high:g}"
        if math.isinf(self.high):
            return f"> {self.low:g}"
        return f"in [{self.low:g}, {self.high:g}]"


@dataclass(frozen=True)
class Verdict:
    """One judgement: the word, the interval it was made on, and, when undecided, the
    edge straddled and the factor of run length that would clear it (inf: none would)."""

    word: str
    low: float
    high: float
    edge: float = math.nan
    longer: float = math.nan

    @property
    def code(self) -> int:
        return CODE[self.word]

    def why(self) -> str:
        """What would decide an undecided verdict, in words ('' when decided)."""
        if self.word != UNDECIDED:
            return ""
        if math.isnan(self.low) or math.isnan(self.high):
            return "no value"
        if not math.isfinite(self.longer):
            return f"on the edge {self.edge:g}: no run length decides it"
        return f"straddles {self.edge:g}: runs about {self.longer:.2g}x longer would decide"


def place(low: float, high: float, band: Band, value: float = math.nan,
          sigma: float = math.nan, z: float = Z) -> Verdict:
    """The verdict on an interval [low, high] against ``band``; ``value`` and ``sigma``
    (if given, the interval being value +- z sigma) say how much longer a run would clear
    a straddled edge."""
    if math.isnan(low) or math.isnan(high):
        return Verdict(UNDECIDED, low, high)
    if band.low <= low and high <= band.high:
        return Verdict(AGREES, low, high)
    if high < band.low or low > band.high:
        return Verdict(DISAGREES, low, high)
    edge = band.low if low < band.low else band.high
    longer = math.nan
    if math.isfinite(value) and sigma > 0:
        distance = abs(value - edge)
        longer = (z * sigma / distance) ** 2 if distance > 0 else math.inf
    return Verdict(UNDECIDED, low, high, edge, longer)


def judge(value: float, sigma: float, band: Band, z: float = Z) -> Verdict:
    """The verdict on value +- z sigma against ``band``; undecided without a value or
    with an error that is not a finite number >= 0."""
    value, sigma = float(value), float(sigma)
    if not (math.isfinite(value) and math.isfinite(sigma) and sigma >= 0):
        return Verdict(UNDECIDED, math.nan, math.nan)
    return place(value - z * sigma, value + z * sigma, band, value, sigma, z)


def equivalent(difference: float, sigma: float, margin: float, z: float = Z) -> Verdict:
    """Equivalence test: agrees when |difference| + z sigma <= margin, disagrees when
    |difference| - z sigma > margin."""
    return judge(difference, sigma, Band(-margin, margin), z)


def z_for_looks(looks: int) -> float:
    """The z of each of ``looks`` tests of one sequential equivalence test, such that a
    false "equivalent" at any of them has a probability of at most that of one test at
    Z (Bonferroni over the looks: valid whatever the correlation between them)."""
    if not (isinstance(looks, int) and looks >= 1):
        raise ValueError(f"looks = {looks!r}: a whole number >= 1")
    normal = NormalDist()
    return normal.inv_cdf(1.0 - normal.cdf(-Z) / looks)


@dataclass(frozen=True)
class Margin:
    """The size of a change of a quantity that matters: ``rel`` of the quantity's own
    size, never below ``floor`` in its natural unit (eta0 for a viscosity, rho0 for a
    density, 1 for a kurtosis)."""

    rel: float
    floor: float
    unit: str

    def of(self, size: float, eta0: float, rho0: float) -> float:
        unit = {"eta0": eta0, "rho0": rho0, "1": 1.0}[self.unit]
        return max(self.rel * abs(size), self.floor * unit)


#: the equivalence margins of the time-step check and of stationarity, per quantity.
#: A viscosity may change by 3% of its own size: under the 5% band of the tightest claim
#: on a component's size (eta_diss = eta0). eta_pot may change by 10% of itself: its claims
#: are on factors (about 10% of eta0, within [5%, 20%]; a crossing within a factor 3), and
#: 10% is under a third of the 50% to the nearest edge of the tightest; 3% is below the
#: precision of the runs at large eta0 (sigma about 1.3% of eta_pot in a dt/2 repeat of
#: 1.1e6 steps), where no check of it could decide. The floor, where a component is
#: consistent with zero, is 3e-4 eta0 for eta_kin, a third of the tightest band on it
#: (|eta_kin| < 1e-3 eta0), and 3e-3 eta0 for the others (a third of the 1% that eta_pot
#: must exceed at large eta0). <rho> may change by 0.005 rho0, a tenth of the 0.05 rho0
#: jump of the density transition. A kurtosis may change by 10% of itself, at least 0.1:
#: near 3.3, where the claims compare it, that is the 0.3 between Gaussian (3) and
#: stretched tails (3.3).
MARGINS = {
    "eta_kin": Margin(0.03, 3e-4, "eta0"),
    "eta_pot": Margin(0.1, 3e-3, "eta0"),
    "eta_diss": Margin(0.03, 3e-3, "eta0"),
    "eta_total": Margin(0.03, 3e-3, "eta0"),
    "eta_energy": Margin(0.03, 3e-3, "eta0"),
    "rho_mean": Margin(0.0, 5e-3, "rho0"),
    "accel_kurtosis": Margin(0.1, 0.1, "1"),
    "velocity_kurtosis": Margin(0.1, 0.1, "1"),
}
