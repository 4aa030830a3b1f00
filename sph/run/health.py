"""Health of a run: the bounds outside which it is stopped, and the diagnosis.

A run that becomes unphysical (a NaN or Inf, a density outside its bounds, a
pair closer than allowed) is stopped with the step, the particle, the quantity
and the likely cause; the drivers keep what they had recorded.
"""

from dataclasses import dataclass

import numpy as np

from ..engine.integrate import Integrator
from .params import Params
from .timestep import TimeStep


@dataclass(frozen=True)
class HealthLimits:
    """Bounds outside which a run is stopped with a diagnosis.

    density: particle densities allowed, in units of rho0. No lower bound by default:
    the smallest density a particle can have is its self term m w(0) = 5 rho0 /
    (pi kappa^2) (0.18 rho0 at kappa = 3), which it has when it has lost all its
    neighbours. In the clustered states at Ma 3 (negative pressures below rho0 pull
    particles into clumps) that happens in sane runs: at Ma 3, eta0 = 0.3 a particle
    reached 0.199 rho0 at step 205,300 while the energy balance held in every tenth of
    the run, the dissipation had no bursts (max/median 1.09) and dt was below every
    limit met. A blow-up shows as a NaN or Inf, a particle crossing the box in one step,
    a density above the upper bound, or a dt above the force, flow or friction limits.
    min_separation: closest pair allowed, in lattice spacings; 0 (the default)
    checks nothing. Close approaches are not a sign of trouble in this model:
    the Lucy force vanishes as r -> 0 (w' ~ r), and in the kinetic regime at Ma 3
    pairs pass within 4e-4 spacings of each other in runs that are otherwise sane.
    """

    density: tuple[float, float] = (0.0, 5.0)
    min_separation: float = 0.0


def diagnose(engine: Integrator, params: Params, step: TimeStep, limits: HealthLimits,
             dt_force_min: float) -> str | None:
    """None if the configuration of ``engine``, a run of ``params`` at ``step``, is sane, else
    what is wrong, where, and the likely cause."""
    problem = _problem(engine, params, limits)
    if problem is None:
        return None
    if dt_force_min < step.dt:
        cause = (f"dt = {step.dt:.3g} is above the force limit {dt_force_min:.3g} "
                 f"reached in this run: use a smaller dt (--dt or --dt-factor)")
    else:
        cause = (f"dt = {step.dt:.3g} ({step.source}) may still be too large for this flow "
                 f"(sound limit {step.limit_sound:.3g}, viscous limit {step.limit_viscous:.3g}); "
                 "try --dt-factor 0.5")
    return f"at step {engine.steps} (t = {engine.time:.6g}): {problem}; {cause}"


def _problem(engine: Integrator, params: Params, limits: HealthLimits) -> str | None:
    """What is wrong with the configuration of ``engine``, or None (at every record of a
    run: each test looks at whole arrays first, and for the particle only on a failure)."""
    axes = "xyz"[:len(engine.positions)]
    for name, values in (*zip(axes, engine.positions),
                         *zip((f"v_{a}" for a in axes), engine.velocities), ("density", engine.d)):
        if not np.isfinite(values).all():
            bad = np.flatnonzero(~np.isfinite(values))[0]
            return f"{name} of particle {engine.ids[bad]} is {values[bad]}"
    for name, values in zip(axes, engine.positions):
        # the wrap moves a particle back by one box length: one that crossed more in a
        # step is left outside
        if values.min() < 0 or values.max() >= params.box_length:
            bad = np.flatnonzero((values < 0) | (values >= params.box_length))[0]
            return (f"particle {engine.ids[bad]} moved farther than the box in one step "
                    f"({name} = {values[bad]:.3g}, L = {params.box_length:g})")
    d = engine.d
    for i, bound, word in ((int(np.argmin(d)), limits.density[0], "below"),  # 0: never
                           (int(np.argmax(d)), limits.density[1], "above")):
        rho = params.mass * d[i] / params.rho0
        if (rho < bound) if word == "below" else (rho > bound):
            return (f"density of particle {engine.ids[i]} is {rho:.3g} rho0, {word} "
                    f"the bound {bound:g} rho0")
    closest = engine.closest_pair() if limits.min_separation > 0 else None
    if closest is not None and closest[0] < limits.min_separation * params.spacing:
        r, i, j = closest
        return (f"particles {engine.ids[i]} and {engine.ids[j]} are "
                f"{r / params.spacing:.3g} spacings apart, closer than {limits.min_separation:g}")
    return None
