"""Time stepping: velocity Verlet with the force evaluated at the half-step velocity.

One step of length dt:

    v <- v + (dt/2) a(r, v~)            half kick
    r <- r + dt v                      drift (and Lees-Edwards wrap)
    d <- d + dt d'(r, v)               a continuity density only: its rate at the new r
    a <- F(r, v) / m                   forces at the new r, with v~ = v the half-step velocity
    v <- v + (dt/2) a                  half kick

This is the DPD velocity Verlet of Groot & Warren (J. Chem. Phys. 107, 4423,
1997) with lambda = 1/2: for the conservative force it is the time-reversible,
second-order velocity Verlet; the dissipative force, which depends on the
velocities, sees the predicted (half-step) velocity, the O(dt) lag that the
time-step-halving check of a campaign measures. Pair forces are antisymmetric,
so the total momentum is conserved to round-off (the peculiar x momentum too:
the Lees-Edwards shift changes v_x and the streaming velocity by the same
amount).

:class:`Integrator` holds the named state (:mod:`sph.engine.state`) of one run;
its :meth:`~Integrator.advance` runs many steps in compiled code and returns the
mean of the raw observables (:data:`sph.engine.stress.OBSERVABLES`) over them.
"""

import math

import numpy as np
from numba import literally, njit, typeof, types
from numba._dispatcher import compute_fingerprint

from .box import image_offset, streaming_velocity, wrap
from .forces import (density_pass, force_pass, friction_scale, pair_friction, pair_geometry,
                     pair_velocities)
from .kernel import kernel_dw_over_r, kernel_w0
from .neighbours import build_pairs, cells_per_side, list_still_valid, sort_by_cell
from .state import Model, PairLists, Setup, new_pair_lists, new_particles, pair_work_rows
from .stress import N_OBSERVABLES, accumulate_kinetic
from .zaxis import add_to, at, plus_product, product, with_room, zero

#: widest Verlet skin the adaptation may choose, as a fraction of h: the passes take every
#: listed pair, and at N = 1024 those beyond h make them cost 0.96 of picking out the
#: pairs inside h at a skin of 0.3 and 1.14 at 0.6; a list that needs more is rebuilt
#: more often, or the pairs are built at every step
MAX_SKIN = 0.3
#: windows (of 64 steps or more) that building the pairs at every step lasts before a
#: Verlet list is tried again: in the kinetic regime a window with the list costs about
#: 10% more a step (so trying costs under 1%), and a flow that has calmed down pays a
#: third more a step until it is tried
DIRECT_WINDOWS = 16


@njit(cache=True)
def _rebuild(particles, lists, box_length, n_cells, offset, rc, direct):
    """Sort by cell and build the compact list: the Verlet list of the pairs closer than
    rc (the passes compute their geometry, :func:`pair_geometry`), or, ``direct``, the
    pairs closer than rc = h with their geometry (where a list would last one step
    whatever its skin); the displacements start again from zero."""
    start = sort_by_cell(particles, box_length, n_cells)
    x, y, z = particles.x, particles.y, particles.z
    if direct:
        compact_j, compact_geo, compact_dz = build_pairs(
            x, y, z, start, n_cells, box_length, offset, rc, lists.compact_first, lists.compact_j,
            lists.compact_geo, lists.compact_dz)
        for k in range(np.uint64(lists.compact_first[-1])):  # r^2 -> r, as pair_geometry gives it
            compact_geo[2, k] = math.sqrt(compact_geo[2, k])
    else:
        compact_j, _, _ = build_pairs(x, y, z, start, n_cells, box_length, offset, rc,
                                      lists.compact_first, lists.compact_j)
        compact_geo = lists.compact_geo
        if compact_geo.shape[1] < compact_j.shape[0]:
            compact_geo = np.empty((4, compact_j.shape[0]), dtype=compact_geo.dtype)
        compact_dz = with_room(lists.compact_dz, compact_geo.shape[1])
    pair_work = lists.pair_work
    if pair_work.shape[1] < compact_geo.shape[1]:
        pair_work = np.empty((pair_work.shape[0], compact_geo.shape[1]))
    particles.disp_x[:] = 0.0
    particles.disp_y[:] = 0.0
    zero(particles.disp_z)
    return PairLists(lists.compact_first, compact_j, compact_geo, pair_work, compact_dz,
                     with_room(lists.pair_z, compact_geo.shape[1]))


@njit(cache=True)
def _forces(particles, lists, model, offset, obs, dt, geometry, summed, kernel, viscous_force,
            density):
    """Densities (the continuity density advanced by ``dt``) and forces with the kernel,
    viscous force and density so named (compiled for each), and the virials into ``obs`` if
    ``summed``; the geometry of the pair list is computed first if ``geometry`` (a Verlet
    list), else the build wrote it."""
    literally(kernel)
    literally(viscous_force)
    literally(density)
    if geometry:
        pair_geometry(particles, lists, model, offset)
    else:
        pair_velocities(particles, lists, model)
    density_pass(particles, lists, model, dt, kernel, density)
    force_pass(particles, lists, model, obs, summed, kernel, viscous_force)


@njit(cache=True)
def _advance(particles, lists, model, rc, n_cells, direct, clock, n_steps, dt, obs, first_step,
             stress_every, kernel, viscous_force, density):
    """``n_steps`` steps of ``dt``; ``clock`` is (time, time since the build, largest
    displacement since the build). ``direct``: build the compact list at every step
    (rc = h, ``n_cells`` for it) instead of keeping a Verlet list. The observables are
    summed into ``obs`` at the steps whose number (``first_step`` the first's) is a multiple
    of ``stress_every``. Returns the lists, the clock, the rebuilds and the steps summed."""
    literally(kernel)
    literally(viscous_force)
    literally(density)
    time, time_since_build, max_disp = clock
    x, y, vx, vy = particles.x, particles.y, particles.vx, particles.vy
    disp_x, disp_y, fx, fy = particles.disp_x, particles.disp_y, particles.fx, particles.fy
    z, vz, disp_z, fz = particles.z, particles.vz, particles.disp_z, particles.fz
    box_length, shear_rate = model.box_length, model.shear_rate
    n = x.shape[0]
    image_vx = shear_rate * box_length
    inv_m = 1.0 / model.mass
    rebuilds = 0
    n_summed = 0
    for s in range(n_steps):
        summed = (first_step + s) % stress_every == 0
        offset_now = image_offset(shear_rate, box_length, time + dt)
        step_max = 0.0
        for i in range(n):
            vx[i] += 0.5 * dt * fx[i] * inv_m
            vy[i] += 0.5 * dt * fy[i] * inv_m
            add_to(vz, i, product(product(0.5 * dt, at(fz, i)), inv_m))
            # peculiar displacement over the step, streaming taken at mid-step y
            y_mid = y[i] + 0.5 * dt * vy[i]
            disp_x[i] += dt * (vx[i] - streaming_velocity(y_mid, shear_rate, box_length))
            disp_y[i] += dt * vy[i]
            x[i] += dt * vx[i]
            y[i] += dt * vy[i]
            step_z = product(dt, at(vz, i))
            add_to(disp_z, i, step_z)
            add_to(z, i, step_z)
            disp_zi = at(disp_z, i)
            dd = plus_product(disp_x[i] ** 2 + disp_y[i] ** 2, disp_zi, disp_zi)
            if dd > step_max:
                step_max = dd
        time += dt
        time_since_build += dt
        max_disp = max(max_disp, math.sqrt(step_max))
        wrap(x, y, z, vx, box_length, offset_now, image_vx)
        if direct or not list_still_valid(rc, model.h, shear_rate, max_disp, time_since_build):
            lists = _rebuild(particles, lists, box_length, n_cells, offset_now, rc, direct)
            time_since_build = 0.0
            max_disp = 0.0
            rebuilds += 1
        _forces(particles, lists, model, offset_now, obs, dt, not direct, summed, kernel,
                viscous_force, density)
        for i in range(n):
            vx[i] += 0.5 * dt * fx[i] * inv_m
            vy[i] += 0.5 * dt * fy[i] * inv_m
            add_to(vz, i, product(product(0.5 * dt, at(fz, i)), inv_m))
        if summed:
            accumulate_kinetic(particles, model, obs)
            n_summed += 1
    return lists, (time, time_since_build, max_disp), rebuilds, n_summed


@njit(cache=True)
def _friction_rate(particles, lists, model, kernel, viscous_force):
    """max_i sum_j k_ij [1/time] over the compact list (:meth:`Integrator.friction_rate`)."""
    literally(kernel)
    literally(viscous_force)
    first, neighbours, geo = lists.compact_first, lists.compact_j, lists.compact_geo
    d = particles.d
    n = d.shape[0]
    rate = np.zeros(n)
    scale = friction_scale(viscous_force, model.eta0, model.mass, model.rho0, particles.z)
    for i in range(n):
        for k in range(first[i], first[i + 1]):
            j = neighbours[k]
            if geo[2, k] >= model.h:  # a pair of the Verlet list beyond h
                continue
            k_ij = scale * abs(kernel_dw_over_r(kernel, geo[2, k] / model.h, model.w0, model.h))
            k_ij = pair_friction(viscous_force, k_ij, d[i], d[j], geo[2, k], model.h)
            rate[i] += k_ij
            rate[j] += k_ij
    return rate.max() if n else 0.0


_SPECIALISED = {}


def _call(dispatcher, *args):
    """``dispatcher(*args)``, whose trailing string arguments name the scheme (kernel,
    viscous force, density).

    numba types a plain string from Python as a string, so every call of a function that
    asks for them as literals (``literally``) would type it again before it finds the
    compiled version: about 0.1 s a call. The compiled version for these literals and
    argument types is looked up once and then called directly. The types are keyed by
    numba's own fingerprint of each argument (what its dispatcher keys its compiled
    versions by): 3 us for the particles against 0.4 ms for their ``typeof``.
    """
    n_values = len(args)
    while n_values and isinstance(args[n_values - 1], str):
        n_values -= 1
    values, names = args[:n_values], args[n_values:]
    key = (dispatcher, tuple(compute_fingerprint(a) for a in values), names)
    if key in _SPECIALISED:
        return _SPECIALISED[key](*args)
    result = dispatcher(*args)
    wanted = (*(typeof(a) for a in values), *(types.literal(a) for a in names))
    _SPECIALISED[key] = next((dispatcher.overloads[s].entry_point for s in dispatcher.signatures
                              if tuple(s) == wanted), dispatcher)
    return result


class Integrator:
    """The named state and the compiled stepper of one run.

    ``setup`` (a :class:`~sph.engine.state.Setup`) is the one source of the model: its
    eta0, its imposed shear rate (0 for a plain periodic box), its schemes, skin and
    dimension (in 3D the positions and velocities take ``z`` and ``vz``; the flow is along
    x, the gradient along y, and z is plainly periodic).
    Positions are kept in [0, L)^D; velocities are lab-frame (streaming included).
    Particles are reordered by cell at every neighbour rebuild; ``ids`` maps the
    storage order back to the particle labels, and :meth:`by_id` returns any
    per-particle array in label order.
    """

    #: particle arrays a checkpoint holds (the scratch arrays are recomputed; d is the
    #: continuity density's state), and those it holds too in 3D
    SAVED = ("x", "y", "vx", "vy", "disp_x", "disp_y", "ids", "d", "fx", "fy")
    SAVED_3D = ("z", "vz", "disp_z", "fz")

    def __init__(self, setup: Setup, x, y, vx, vy, time=0.0, *, z=None, vz=None):
        given = {"x": x, "y": y, "vx": vx, "vy": vy, "z": z, "vz": vz}
        wanted = ("x", "y", "vx", "vy") + (("z", "vz") if setup.dimension == 3 else ())
        extra = [name for name, values in given.items()
                 if values is not None and name not in wanted]
        if extra or any(given[name] is None for name in wanted):
            raise ValueError(f"a {setup.dimension}D run takes {', '.join(wanted)}"
                             + (f", not {', '.join(extra)}" if extra else ""))
        if len({len(given[name]) for name in wanted}) > 1:
            raise ValueError(f"{', '.join(wanted)} differ in length: "
                             f"{', '.join(str(len(given[name])) for name in wanted)}")
        self._allocate(setup, len(x), time)
        for name in wanted:
            getattr(self.particles, name)[:] = given[name]
        wrap(self.x, self.y, self.particles.z, self.vx, self.model.box_length, self.offset,
             self.model.shear_rate * self.model.box_length)
        self._rebuild()
        self._forces(np.zeros(N_OBSERVABLES), density="summation")  # the continuity density's start
        self.measure()

    @classmethod
    def of(cls, setup: Setup, positions, velocities, time=0.0) -> "Integrator":
        """An integrator from the D coordinate arrays of the positions, (x, y) or (x, y, z),
        and of the velocities."""
        (x, y, *z), (vx, vy, *vz) = positions, velocities
        return cls(setup, x, y, vx, vy, time, z=z[0] if z else None, vz=vz[0] if vz else None)

    def _allocate(self, setup: Setup, n: int, time: float) -> None:
        self.setup = setup
        self.model = Model(w0=kernel_w0(setup.kernel, setup.h, setup.dimension),
                           **{name: float(getattr(setup, name)) for name in Model._fields
                              if name != "w0"})
        self.particles = new_particles(n, setup.dimension)
        self.time = float(time)
        self._set_skin(setup.skin)
        if setup.dimension == 2:
            reach = math.pi * self.rc**2 / self.model.box_length**2
        else:
            reach = 4.0 / 3.0 * math.pi * self.rc**3 / self.model.box_length**3
        capacity = max(64, int(1.5 * n * reach * n / 2))
        self.lists = new_pair_lists(n, capacity, setup.dimension)
        self.rebuilds = 0
        self.steps = 0
        self.time_since_build = 0.0
        self.max_disp = 0.0
        self.window = (0, 0)  # steps and rebuilds since the skin was last reconsidered
        # building the pairs inside h at every step instead of a Verlet list (the next
        # step on), for how many windows, and how the current compact list was made
        self.direct = False
        self.direct_windows = 0
        self.lists_direct = False
        # the stress summed at every step (see advance), and the steps it was summed at
        self.kinetic = False
        self.summed_steps = 0

    def _set_skin(self, skin: float) -> None:
        self.skin = float(skin)
        self.rc = self.model.h * (1.0 + self.skin)
        self.n_cells = cells_per_side(self.model.box_length, self.rc)

    @property
    def _build(self) -> tuple[float, int]:
        """(rc, cells a side) of the builds in the current mode."""
        if self.direct:
            return self.model.h, cells_per_side(self.model.box_length, self.model.h)
        return self.rc, self.n_cells

    def _adapt_skin(self, n_steps: int, rebuilds: int) -> None:
        """Every 64 steps or more, reconsider the skin from the steps per rebuild:
        below 8 (a build costs about two steps) widen it by 1.5, above 64 narrow
        it back towards ``setup.skin``; below 1.5 (particles move further in a
        step than any affordable skin) build the pairs inside h at every step
        instead (no skin, and the build writes the pair geometry, so a step costs
        a build and the two passes), for :data:`DIRECT_WINDOWS` windows, and then
        try a Verlet list of ``setup.skin`` again. The flow is :attr:`kinetic` from the
        first window that builds the pairs at every step until a Verlet list lasts again.

        The kinetic regime moves particles fast: there a wider list that lasts
        beats rebuilding nearly every step. Deterministic (it depends only on
        the trajectory and the block sizes), so runs stay reproducible bit for bit.
        """
        self.window = (self.window[0] + n_steps, self.window[1] + rebuilds)
        steps, builds = self.window
        if steps < 64:
            return
        self.window = (0, 0)
        if self.direct:
            self.direct_windows += 1
            if self.direct_windows >= DIRECT_WINDOWS:
                self.direct, self.direct_windows = False, 0
                self._set_skin(self.setup.skin)
                self.max_disp = math.inf  # the next step builds the list
            return
        if steps < 1.5 * builds:
            self.direct = self.kinetic = True
            return
        self.kinetic = False
        if steps < 8 * builds:
            skin = min(1.5 * self.skin, MAX_SKIN,
                       0.999 * 0.5 * self.model.box_length / self.model.h - 1)
        elif 64 * builds < steps:
            skin = max(self.skin / 1.5, self.setup.skin)
        else:
            return
        if skin != self.skin:
            # the next step rebuilds with it (before its forces: a rebuild reorders particles)
            self._set_skin(skin)
            self.max_disp = math.inf

    @property
    def _saved_names(self) -> tuple:
        return self.SAVED + (self.SAVED_3D if self.setup.dimension == 3 else ())

    def save(self) -> dict:
        """Everything needed to continue this run bit for bit (copies)."""
        saved = {name: np.copy(getattr(self.particles, name)) for name in self._saved_names}
        n_compact = int(self.lists.compact_first[-1])
        if self.setup.dimension == 3:
            saved["compact_dz"] = self.lists.compact_dz[:n_compact].copy()
        saved.update(compact_first=self.lists.compact_first.copy(),
                     compact_j=self.lists.compact_j[:n_compact].copy(),
                     compact_geo=self.lists.compact_geo[:, :n_compact].copy(),
                     direct=int(self.direct), direct_windows=self.direct_windows,
                     lists_direct=int(self.lists_direct), kinetic=int(self.kinetic),
                     summed_steps=self.summed_steps,
                     skin=self.skin, window=np.array(self.window), time=self.time,
                     time_since_build=self.time_since_build, max_disp=self.max_disp,
                     steps=self.steps, rebuilds=self.rebuilds)
        return saved

    @classmethod
    def restore(cls, setup: Setup, saved: dict) -> "Integrator":
        """An integrator continuing exactly where the one that made ``saved`` stopped."""
        engine = cls.__new__(cls)
        engine._allocate(setup, len(saved["ids"]), float(saved["time"]))
        for name in engine._saved_names:
            getattr(engine.particles, name)[...] = saved[name]
        compact_j = np.asarray(saved["compact_j"], dtype=np.uint32)
        capacity = max(engine.lists.compact_j.shape[0], compact_j.shape[0])
        in_3d = setup.dimension == 3
        engine.lists = engine.lists._replace(
            compact_first=np.asarray(saved["compact_first"], dtype=np.uint32).copy(),
            compact_j=np.zeros(capacity, dtype=np.uint32), compact_geo=np.zeros((4, capacity)),
            pair_work=np.zeros((pair_work_rows(setup.dimension), capacity)),
            compact_dz=np.zeros(capacity) if in_3d else None,
            pair_z=np.zeros(capacity) if in_3d else None)
        engine.lists.compact_j[: compact_j.shape[0]] = compact_j
        engine.lists.compact_geo[:, : compact_j.shape[0]] = saved["compact_geo"]
        if in_3d:
            engine.lists.compact_dz[: compact_j.shape[0]] = saved["compact_dz"]
        engine.direct = bool(saved["direct"])
        engine.direct_windows = int(saved["direct_windows"])
        engine.lists_direct = bool(saved["lists_direct"])
        engine.kinetic = bool(saved["kinetic"])
        engine.summed_steps = int(saved["summed_steps"])
        engine._set_skin(float(saved["skin"]))
        engine.window = tuple(int(v) for v in saved["window"])
        engine.time_since_build = float(saved["time_since_build"])
        engine.max_disp = float(saved["max_disp"])
        engine.steps = int(saved["steps"])
        engine.rebuilds = int(saved["rebuilds"])
        return engine

    @property
    def offset(self) -> float:
        """x-shift of the image above now [length]."""
        return image_offset(self.model.shear_rate, self.model.box_length, self.time)

    x = property(lambda self: self.particles.x, doc="positions x, storage order")
    y = property(lambda self: self.particles.y, doc="positions y, storage order")
    vx = property(lambda self: self.particles.vx, doc="velocities v_x (lab frame)")
    vy = property(lambda self: self.particles.vy, doc="velocities v_y")
    ids = property(lambda self: self.particles.ids, doc="particle label of each slot")
    d = property(lambda self: self.particles.d, doc="number densities at the last forces")
    fx = property(lambda self: self.particles.fx, doc="forces F_x at the last evaluation")
    fy = property(lambda self: self.particles.fy, doc="forces F_y at the last evaluation")
    z = property(lambda self: self.particles.z, doc="positions z, storage order (3D; else None)")
    vz = property(lambda self: self.particles.vz, doc="velocities v_z (3D; else None)")
    fz = property(lambda self: self.particles.fz, doc="forces F_z at the last evaluation (3D)")

    def _rebuild(self):
        rc, n_cells = self._build
        self.lists = _rebuild(self.particles, self.lists, self.model.box_length, n_cells,
                              self.offset, rc, self.direct)
        self.lists_direct = self.direct
        self.time_since_build = 0.0
        self.max_disp = 0.0

    def _forces(self, obs, density=None) -> None:
        """Densities and forces of the current configuration (a continuity density as it
        is, or ``density`` so named instead of the run's)."""
        _call(_forces, self.particles, self.lists, self.model, self.offset, obs, 0.0,
              not self.lists_direct, True, self.setup.kernel, self.setup.viscous_force,
              density or self.setup.density)

    def advance(self, n_steps: int, dt: float, stress_every: int = 1) -> np.ndarray:
        """Run ``n_steps`` steps of ``dt``; mean of the raw observables over the steps
        whose number (counted over the run, from 1) is a multiple of ``stress_every``, or
        over every step while the flow is kinetic (:attr:`kinetic`).

        The forces are computed at every step (those of a step not summed to within a few
        ulp of a summed one's: LLVM contracts the pair loop's multiply-adds otherwise); only
        the virials and the kinetic tensor are summed less often, which takes 13-19% off a
        step with a Verlet list.
        """
        every = 1 if self.kinetic else int(stress_every)
        if every < 1 or (n_steps > 0 and (self.steps + n_steps) // every == self.steps // every):
            raise ValueError(f"stress_every = {stress_every!r} sums no step of steps "
                             f"{self.steps + 1}-{self.steps + n_steps}: it must be a positive "
                             "integer that divides the steps of a block")
        obs = np.zeros(N_OBSERVABLES)
        rc, n_cells = self._build
        self.lists, clock, rebuilds, summed = _call(
            _advance, self.particles, self.lists, self.model, rc, n_cells, self.direct,
            (self.time, self.time_since_build, self.max_disp), n_steps, dt, obs,
            self.steps + 1, every, self.setup.kernel, self.setup.viscous_force,
            self.setup.density)
        if n_steps > 0:
            self.lists_direct = self.direct
        self.time, self.time_since_build, self.max_disp = clock
        self.rebuilds += rebuilds
        self.steps += n_steps
        self.summed_steps += summed
        self._adapt_skin(n_steps, rebuilds)
        return obs / summed

    def measure(self) -> np.ndarray:
        """Raw observables of the current configuration (one force evaluation, no step)."""
        obs = np.zeros(N_OBSERVABLES)
        self._forces(obs)
        accumulate_kinetic(self.particles, self.model, obs)
        return obs

    def _pair_list(self):
        """(first, j) of the list the forces were taken from: the Verlet list's pairs, or
        the pairs inside h where it was built directly."""
        return self.lists.compact_first, self.lists.compact_j

    @property
    def n_pairs(self) -> int:
        """Pairs in that list (closer than h + skin at the last build, or than h)."""
        return int(self._pair_list()[0][-1])

    def listed_pairs(self) -> set:
        """That list as a set of (i, j), storage order, for tests."""
        first, neighbours = self._pair_list()
        return {(i, int(j)) for i in range(len(self.x))
                for j in neighbours[first[i]:first[i + 1]]}

    def pair_distances(self) -> np.ndarray:
        """Distances r_ij [length] of the pairs inside h at the last force evaluation, each
        pair once (for g(r))."""
        r = self.lists.compact_geo[2, :int(self.lists.compact_first[-1])]
        return r[r < self.model.h]

    @property
    def n_interacting(self) -> int:
        """Pairs inside h at the last force evaluation."""
        return len(self.pair_distances())

    def closest_pair(self) -> tuple[float, int, int] | None:
        """(r, i, j) of the closest pair at the last force evaluation; None if none is inside h."""
        compact_first, compact_j, compact_geo = (self.lists.compact_first, self.lists.compact_j,
                                                 self.lists.compact_geo)
        n_compact = int(compact_first[-1])
        if n_compact == 0:
            return None
        k = int(np.argmin(compact_geo[2, :n_compact]))
        if compact_geo[2, k] >= self.model.h:
            return None
        i = int(np.searchsorted(compact_first, k, side="right")) - 1
        return float(compact_geo[2, k]), i, int(compact_j[k])

    def friction_rate(self) -> float:
        """Largest friction rate max_i sum_j k_ij [1/time] at the last force evaluation.

        k_ij = 3 eta0 |w'_ij| / (r_ij m d_i d_j) is the largest rate at which the pair's
        Eq. (5) force relaxes its relative velocity (the eigenvalue 9 of 4 e e + 5 I,
        times eta0 m |w'| / (3 rho_i rho_j r)); (a + b) / c instead of 3 for another
        :class:`~sph.engine.forces.ViscousForce`. By Gershgorin the friction matrix has no
        eigenvalue above 2 max_i sum_j k_ij, so an explicit step is stable for the
        friction while dt <= 1 / this rate. On a lattice (Lucy) it is about 30 eta0 / h^2;
        particles in thinned regions (small d_i) raise it.
        """
        return _call(_friction_rate, self.particles, self.lists, self.model,
                     self.setup.kernel, self.setup.viscous_force)

    def by_id(self, values: np.ndarray) -> np.ndarray:
        """``values`` (in storage order) reordered by particle label."""
        out = np.empty_like(values)
        out[self.ids] = values
        return out

    @property
    def positions(self) -> tuple:
        """(x, y) or (x, y, z), storage order."""
        return (self.x, self.y) + ((self.z,) if self.z is not None else ())

    @property
    def velocities(self) -> tuple:
        """(v_x, v_y) or (v_x, v_y, v_z), lab frame, storage order."""
        return (self.vx, self.vy) + ((self.vz,) if self.vz is not None else ())

    def accelerations(self):
        """(a_x, a_y[, a_z]) [length/time^2] at the last force evaluation, storage order."""
        forces = (self.fx, self.fy) + ((self.fz,) if self.fz is not None else ())
        return tuple(f / self.model.mass for f in forces)

    def peculiar_velocities(self):
        """(c_x, c_y[, c_z]): velocities less the streaming profile, storage order."""
        streaming = streaming_velocity(self.y, self.model.shear_rate, self.model.box_length)
        return (self.vx - streaming, *(v.copy() for v in self.velocities[1:]))
