"""Model and numerical parameters: one frozen, validated dataclass.

Units: the box length L, the density rho0 and the inverse shear rate set the
scales (the paper takes L = rho0 = shear_rate = 1). The Mach number is based on
the velocity difference across the box, Ma = shear_rate L / c_s, so Ma = 0.1
gives c_s = 10 and Ma = 3 gives c_s = 1/3. The model is the paper's 2D one, or the
same in 3D (``dimension``): a cubic box with the flow along x, the gradient along y
and z plainly periodic.
"""

import dataclasses
import math
import types
from dataclasses import dataclass
from typing import NamedTuple

from ..engine.forces import DENSITIES, VISCOUS_FORCES
from ..engine.kernel import DIMENSIONS, KERNELS
from ..errors import ParameterError

BOUNDARIES = ("lees-edwards", "periodic")
#: the names each choice of a run allows (the engine's tables): what Params accepts, what
#: the CLI offers and what the config schema's enums must list
CHOICES = {"kernel": tuple(KERNELS), "viscous_force": tuple(VISCOUS_FORCES),
           "density": tuple(DENSITIES), "boundary": BOUNDARIES}

#: largest n_side in 2D: memory (about 1.5 kB a particle) of one node; in 3D n_side^3
#: may not exceed MAX_N_SIDE^2 either (n_side <= 161)
MAX_N_SIDE = 2048
#: Mach numbers the engine can run: the paper's 0.1 and 3 with decades to spare
MACH_RANGE = (1e-3, 100.0)
#: largest eta0 in units of rho0 shear_rate L^2 (the paper sweeps 1e-5 ... 1)
MAX_ETA0 = 100.0
#: largest seed: 32 bits, as the config schema allows
MAX_SEED = 2**32 - 1


class Bounds(NamedTuple):
    """The fixed range of a numeric field: ``low`` <= value (< if not ``low_allowed``) <=
    ``high``; None: no bound on that side."""

    low: float | None = None
    low_allowed: bool = True
    high: float | None = None

    def above_low(self, value) -> bool:
        return self.low is None or (value >= self.low if self.low_allowed else value > self.low)

    def below_high(self, value) -> bool:
        return self.high is None or value <= self.high

    def holds(self, value) -> bool:
        return self.above_low(value) and self.below_high(value)


#: the fixed ranges of the numeric fields, which the config schema must not narrow; kappa's
#: upper bound (h + skin below L/2) and eta0's (MAX_ETA0) depend on other fields
BOUNDS = {"n_side": Bounds(4, high=MAX_N_SIDE), "kappa": Bounds(1, low_allowed=False),
          "mach": Bounds(MACH_RANGE[0], high=MACH_RANGE[1]), "eta0": Bounds(0, low_allowed=False),
          "gamma": Bounds(1), "shear_rate": Bounds(0, low_allowed=False),
          "rho0": Bounds(0, low_allowed=False), "box_length": Bounds(0, low_allowed=False),
          "dt": Bounds(0, low_allowed=False), "seed": Bounds(0, high=MAX_SEED),
          "skin": Bounds(0, high=1), "dimension": Bounds(2, high=3)}


@dataclass(frozen=True)
class Params:
    """Parameters of one SPH run.

    n_side      particles per side of the initial square (cubic) lattice; N = n_side^D
    kappa       kernel support over lattice spacing, h = kappa L / n_side
    kernel      smoothing kernel of support h (:data:`sph.engine.kernel.KERNELS`; the
                paper's is Lucy's)
    viscous_force  the dissipative pair force (:data:`sph.engine.forces.VISCOUS_FORCES`;
                the paper's is Eq. 5, "espanol-revenga")
    density     summation (Eq. 1, the paper's) or continuity (:data:`sph.engine.forces.DENSITIES`)
    mach        Ma = shear_rate L / c_s
    eta0        input shear viscosity [mass/(length time)] (Eq. 5)
    gamma       exponent of the equation of state (Eq. 6)
    shear_rate  imposed shear rate [1/time]
    rho0        reference density [mass/length^D]
    box_length  L [length]
    dt          time step [time]; None chooses it (see :mod:`sph.run.timestep`)
    seed        seed of the initial perturbation
    skin        Verlet skin as a fraction of h (the engine widens it where the list lasts
                under 8 steps; 0.05: fewer listed pairs for more frequent rebuilds, the
                faster calm step, docs/performance.md)
    boundary    "lees-edwards" (sheared at shear_rate) or "periodic" (no shear: the
                relaxation and the shear wave); c_s is set by shear_rate either way
    dimension   D = 2 (the paper's) or 3
    """

    n_side: int = 32
    kappa: float = 3.0
    kernel: str = "lucy"
    viscous_force: str = "espanol-revenga"
    density: str = "summation"
    mach: float = 0.1
    eta0: float = 0.1
    gamma: float = 7.0
    shear_rate: float = 1.0
    rho0: float = 1.0
    box_length: float = 1.0
    dt: float | None = None
    seed: int = 1
    skin: float = 0.05
    boundary: str = "lees-edwards"
    dimension: int = 2

    def __post_init__(self):
        def need(name, ok, allowed):
            if not ok:
                raise ParameterError(f"{name} = {getattr(self, name)!r} is not allowed: {allowed}")

        for name in ("kappa", "mach", "eta0", "gamma", "shear_rate", "rho0", "box_length", "skin"):
            value = getattr(self, name)
            need(name, isinstance(value, (int, float)) and not isinstance(value, bool)
                 and math.isfinite(value), "a finite number is required")
        need("n_side", isinstance(self.n_side, int) and not isinstance(self.n_side, bool)
             and BOUNDS["n_side"].above_low(self.n_side),
             f"an integer >= {BOUNDS['n_side'].low} is required")
        need("dimension", isinstance(self.dimension, int) and not isinstance(self.dimension, bool)
             and self.dimension in DIMENSIONS, f"one of {', '.join(map(str, DIMENSIONS))}")
        largest = MAX_N_SIDE if self.dimension == 2 else int(round(MAX_N_SIDE ** (2 / 3)))
        need("n_side", self.n_side <= largest,
             f"n_side <= {largest} in {self.dimension}D (N = {largest**self.dimension:.2g}: the "
             "engine needs about 1.5 kB a particle, so larger boxes do not fit in the memory "
             "of one node)")
        need("mach", BOUNDS["mach"].holds(self.mach),
             f"{MACH_RANGE[0]:g} <= Ma <= {MACH_RANGE[1]:g} (the sound-limited dt grows as "
             "Ma: below, a shear time takes more than 4e5 steps at n_side = 32; above, the "
             "pressure, as 1/Ma^2, no longer keeps the particles apart)")
        need("eta0", BOUNDS["eta0"].holds(self.eta0), "eta0 must be > 0")
        max_eta0 = MAX_ETA0 * self.rho0 * self.shear_rate * self.box_length**2
        need("eta0", self.eta0 <= max_eta0,
             f"eta0 <= {max_eta0:g} ({MAX_ETA0:g} rho0 shear_rate L^2; the paper's largest "
             "is 1): the viscous dt shrinks as 1/eta0, and at the bound a shear time already "
             "takes about 6e5 steps at n_side = 32")
        need("gamma", BOUNDS["gamma"].holds(self.gamma), "gamma must be >= 1")
        need("shear_rate", BOUNDS["shear_rate"].holds(self.shear_rate),
             "the shear rate must be > 0 (it also sets c_s)")
        need("rho0", BOUNDS["rho0"].holds(self.rho0), "rho0 must be > 0")
        need("box_length", BOUNDS["box_length"].holds(self.box_length), "L must be > 0")
        need("skin", BOUNDS["skin"].holds(self.skin), "the skin is a fraction of h in [0, 1]")
        max_kappa = 0.5 * self.n_side / (1 + self.skin)
        need("kappa", BOUNDS["kappa"].holds(self.kappa) and self.kappa < max_kappa,
             f"1 < kappa < {max_kappa:g} (h + skin must stay below L/2 for n_side = {self.n_side})")
        need("dt", self.dt is None or (isinstance(self.dt, (int, float)) and math.isfinite(self.dt)
                                       and BOUNDS["dt"].holds(self.dt)),
             "dt must be > 0, or None to choose it")
        for name in ("boundary", "kernel", "viscous_force", "density"):
            value = getattr(self, name)
            need(name, isinstance(value, str) and value in CHOICES[name],
                 f"one of {', '.join(CHOICES[name])}")
        need("seed", isinstance(self.seed, int) and not isinstance(self.seed, bool)
             and BOUNDS["seed"].above_low(self.seed), f"an integer >= {BOUNDS['seed'].low} is required")
        need("seed", BOUNDS["seed"].below_high(self.seed), f"seed <= {MAX_SEED} (32 bits)")

    def replace(self, **changes) -> "Params":
        """A copy with some fields changed (validated again)."""
        return dataclasses.replace(self, **changes)

    @property
    def imposed_shear_rate(self) -> float:
        """The shear rate the boundary imposes [1/time]: 0 in a plain periodic box."""
        return self.shear_rate if self.boundary == "lees-edwards" else 0.0

    @property
    def n_particles(self) -> int:
        return self.n_side**self.dimension

    @property
    def spacing(self) -> float:
        """Lattice spacing dx = L / n_side [length]."""
        return self.box_length / self.n_side

    @property
    def h(self) -> float:
        """Kernel support h = kappa dx [length]."""
        return self.kappa * self.spacing

    @property
    def volume(self) -> float:
        """L^D [length^D]."""
        return self.box_length**self.dimension

    @property
    def mass(self) -> float:
        """Particle mass m = rho0 L^D / N [mass]."""
        return self.rho0 * self.volume / self.n_particles

    @property
    def c_s(self) -> float:
        """Speed of sound c_s = shear_rate L / Ma [length/time]."""
        return self.shear_rate * self.box_length / self.mach

    @property
    def p0(self) -> float:
        """EOS pressure scale p0 = rho0 c_s^2 / gamma, from c_s^2 = gamma p0 / rho0."""
        return self.rho0 * self.c_s**2 / self.gamma

    def as_attrs(self) -> dict:
        """Every parameter and the derived quantities, for netCDF attributes."""
        attrs = {k: v for k, v in dataclasses.asdict(self).items() if v is not None}
        attrs.update(n_particles=self.n_particles, h=self.h, mass=self.mass, c_s=self.c_s,
                     p0=self.p0, spacing=self.spacing,
                     **VISCOUS_FORCES[self.viscous_force].attrs(self.eta0, self.rho0, self.c_s,
                                                                 self.h, self.dimension))
        return attrs

    @classmethod
    def from_attrs(cls, attrs) -> "Params":
        """Rebuild from netCDF attributes written by :meth:`as_attrs`."""
        kwargs = {}
        for field in dataclasses.fields(cls):
            if field.name in attrs:
                value = attrs[field.name]
                kwargs[field.name] = field_type(field.name)(
                    value.item() if hasattr(value, "item") else value)
        return cls(**kwargs)


def field_type(name: str) -> type:
    """The type of the values of the Params field ``name``: int, float or str (that of a
    field that may be None, such as dt, without the None)."""
    kind = {f.name: f.type for f in dataclasses.fields(Params)}[name]
    if isinstance(kind, types.UnionType):
        (kind,) = set(kind.__args__) - {type(None)}
    return kind
