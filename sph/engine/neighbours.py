"""Verlet pair list with a skin, built from a cell list that sees sheared images.

The list holds every pair (i < j) closer than rc = h + skin under the
Lees-Edwards minimum image (:func:`sph.engine.box.separation`). It stores indices
only: the geometry is recomputed at each step, so a particle crossing the box
edge does not invalidate it. Building is O(N): particles are sorted by cell
(which also keeps neighbours close in memory), and for each particle the cells
within ``reach`` rows and columns (and layers in 3D) are scanned (5 x 5 cells of at
least rc/2, or 3 x 3 of at least rc in small boxes; 5 x 5 x 5 or 3 x 3 x 3 in 3D); in a
row reached across the top or bottom edge the x range is shifted by the image offset and
spans one cell more. In 3D z is plainly periodic.

Where the list would last about one step whatever its skin (the kinetic regime),
the integrator instead builds the pairs closer than h at every step and has the
build write their geometry (dx, dy, r^2 and the image; dz in 3D) as it tests them: the
compact list of :mod:`sph.engine.forces`, with no skin and no second geometry pass.

The list stays valid while no pair can have come from beyond rc to within h.
With D = 2 max_i |peculiar displacement of i since the build| and the affine
drift of the shear, a pair's distance r obeys
r(t) >= (r0 + D) exp(-shear_rate t) - 2 D (Gronwall on dr/dt = shear_rate y_ij e_x
+ c_ij), so the list is rebuilt as soon as (rc + D) exp(-shear_rate t) - 2 D <= h.
"""

import math

import numpy as np
from numba import njit, types
from numba.extending import overload

from .box import separation
from .zaxis import at, choose, difference, grown, periodic_image, permute, plus_product, put


@njit(cache=True, inline="always")
def _cell(u, n_cells):
    """Cell index of coordinate u (in cell widths); a non-finite u (a run blowing
    up) goes to cell 0 instead of indexing out of bounds."""
    if u >= 0.0 and u < n_cells:
        return int(u)
    return n_cells - 1 if u >= n_cells else 0


def _layer(z, i, cell_width, n_cells):
    """The cell layer of particle i along z, 0 in 2D (``z`` None); compiled code only."""
    raise NotImplementedError("_layer is resolved at compile time in numba code")


@overload(_layer, inline="always")
def _layer_overload(z, i, cell_width, n_cells):
    if isinstance(z, types.NoneType):
        return lambda z, i, cell_width, n_cells: 0
    return lambda z, i, cell_width, n_cells: _cell(z[i] / cell_width, n_cells)


@njit(cache=True)
def sort_by_cell(particles, box_length, n_cells):
    """Reorder the particles by cell (x fastest, then y, then z in 3D); returns the cell
    start offsets.

    Positions, velocities, displacements, densities (the continuity density is a state)
    and labels are permuted; forces are not (the caller recomputes them after a rebuild).
    """
    x, y, z = particles.x, particles.y, particles.z
    n = x.shape[0]
    n_all = choose(z, 1, n_cells) * n_cells * n_cells
    cell_width = box_length / n_cells
    cell = np.empty(n, dtype=np.int64)
    start = np.zeros(n_all + 1, dtype=np.int64)
    for i in range(n):
        cx = _cell(x[i] / cell_width, n_cells)
        cy = _cell(y[i] / cell_width, n_cells)
        cz = _layer(z, i, cell_width, n_cells)
        cell[i] = (cz * n_cells + cy) * n_cells + cx
        start[cell[i] + 1] += 1
    for c in range(n_all):
        start[c + 1] += start[c]
    fill = start[:-1].copy()
    order = np.empty(n, dtype=np.int64)
    for i in range(n):
        order[fill[cell[i]]] = i
        fill[cell[i]] += 1
    for values in (x, y, particles.vx, particles.vy, particles.disp_x, particles.disp_y,
                   particles.d):
        values[:] = values[order]
    permute(z, order)
    permute(particles.vz, order)
    permute(particles.disp_z, order)
    particles.ids[:] = particles.ids[order]
    return start


def _grown_geometry(geometry, needed):
    """``geometry`` with room for ``needed`` pairs (a larger copy), or None for None;
    compiled code only."""
    raise NotImplementedError("_grown_geometry is resolved at compile time in numba code")


def _put_geometry(geometry, k, dx, dy, r2, s):
    """Pair k's dx, dy, r^2 and image sign into ``geometry``; nothing for None;
    compiled code only."""
    raise NotImplementedError("_put_geometry is resolved at compile time in numba code")


@overload(_grown_geometry, inline="always")
def _grown_geometry_overload(geometry, needed):
    if isinstance(geometry, types.NoneType):
        return lambda geometry, needed: geometry

    def grown_rows(geometry, needed):
        bigger = np.empty((geometry.shape[0], max(2 * geometry.shape[1], needed)),
                          dtype=geometry.dtype)
        bigger[:, : geometry.shape[1]] = geometry
        return bigger
    return grown_rows


@overload(_put_geometry, inline="always")
def _put_geometry_overload(geometry, k, dx, dy, r2, s):
    if isinstance(geometry, types.NoneType):
        return lambda geometry, k, dx, dy, r2, s: None

    def store(geometry, k, dx, dy, r2, s):
        geometry[0, k] = dx
        geometry[1, k] = dy
        geometry[2, k] = r2
        geometry[3, k] = s
    return store


@njit(cache=True)
def build_pairs(x, y, z, start, n_cells, box_length, offset, rc, first, neighbours,
                geometry=None, geometry_dz=None):
    """Half Verlet list in compressed rows: the j > i of particle i closer than rc
    are ``neighbours[first[i]:first[i + 1]]``.

    With a ``geometry`` array, the rows of each pair's dx, dy, r^2 [length^2] and
    image sign s are written too (the compact list of :mod:`sph.engine.forces`,
    when rc = h), and in 3D its dz into ``geometry_dz``; ``geometry=None`` compiles
    without them. ``z`` is None in 2D.

    Particles must be sorted by cell (``start`` from :func:`sort_by_cell`). Cells
    are at least rc / reach wide, and the cells within ``reach`` rows, columns (and
    layers) are scanned (the finer the cells, the fewer candidates beyond rc). Each
    scanned cell is one image of the box, so the image shift of its particles (y by 0
    or +-L with x by +-offset; x, and z, by a multiple of L) is known per cell and the
    inner loop needs no minimum-image arithmetic. Returns ``neighbours``, a larger copy
    when it overflowed, ``geometry`` and ``geometry_dz`` (likewise). With fewer than
    2 reach + 2 cells a side every pair is tested with :func:`sph.engine.box.separation`
    (small boxes).
    """
    n = x.shape[0]
    rc2 = rc * rc
    n_pairs = 0
    cell_width = box_length / n_cells
    reach = max(1, int(math.ceil(rc / cell_width)))
    if n_cells < 2 * reach + 2:
        for i in range(n):
            first[i] = n_pairs
            if n_pairs + n > neighbours.shape[0]:
                neighbours = grown(neighbours, n_pairs + n)
                geometry = _grown_geometry(geometry, n_pairs + n)
                geometry_dz = grown(geometry_dz, n_pairs + n)
            zi = at(z, i)
            for j in range(i + 1, n):
                dx, dy, s = separation(x[i], y[i], x[j], y[j], box_length, offset)
                dz = periodic_image(difference(zi, z, j), box_length)
                r2 = plus_product(dx * dx + dy * dy, dz, dz)
                if r2 < rc2:
                    neighbours[n_pairs] = j
                    _put_geometry(geometry, n_pairs, dx, dy, r2, s)
                    put(geometry_dz, n_pairs, dz)
                    n_pairs += 1
        first[n] = n_pairs
        return neighbours, geometry, geometry_dz
    shift = offset / cell_width
    n_layers = choose(z, 1, n_cells)
    reach_z = min(reach, n_layers - 1)  # 0 in 2D: one layer
    most = 0
    for c in range(n_layers * n_cells * n_cells):
        most = max(most, start[c + 1] - start[c])
    scanned_cells = (2 * reach_z + 1) * (2 * reach + 1) * (2 * reach + 2)
    # the cells around a cell as runs of cells adjacent in storage (a row of one image,
    # split where it wraps in x), with the shift of i into their image
    run_first = np.empty((2 * reach_z + 1) * 2 * (2 * reach + 1), dtype=np.int64)
    run_last = np.empty_like(run_first)
    x_shift = np.empty(run_first.shape[0])
    y_image_of = np.empty(run_first.shape[0])  # -1, 0 or +1: the image of the run's rows
    z_shift = np.empty(run_first.shape[0])
    for cz in range(n_layers):
        for cy in range(n_cells):
            for cx in range(n_cells):
                c = (cz * n_cells + cy) * n_cells + cx
                n_runs = 0
                for sz in range(-reach_z, reach_z + 1):
                    layer = cz + sz
                    z_wraps = (1 if layer >= n_layers else 0) - (1 if layer < 0 else 0)
                    base = (layer - z_wraps * n_layers) * n_cells * n_cells
                    for sy in range(-reach, reach + 1):
                        row = cy + sy
                        if row >= n_cells:  # image above: x + offset, y + L
                            row, image = row - n_cells, 1
                            col0, width = int(math.floor(cx - shift)) - reach, 2 * reach + 2
                        elif row < 0:  # image below: x - offset, y - L
                            row, image = row + n_cells, -1
                            col0, width = int(math.floor(cx + shift)) - reach, 2 * reach + 2
                        else:
                            image, col0, width = 0, cx - reach, 2 * reach + 1
                            if reach <= cx < n_cells - reach:  # the common case: one run, no image
                                if base + row * n_cells + cx + reach >= c:
                                    run_first[n_runs] = base + row * n_cells + cx - reach
                                    run_last[n_runs] = base + row * n_cells + cx + reach
                                    x_shift[n_runs] = 0.0
                                    y_image_of[n_runs] = 0.0
                                    z_shift[n_runs] = z_wraps * box_length
                                    n_runs += 1
                                continue
                        for k in range(width):
                            col = col0 + k
                            wraps = 0  # the x image of the column (no division: it is slow)
                            while col < 0:
                                col += n_cells
                                wraps -= 1
                            while col >= n_cells:
                                col -= n_cells
                                wraps += 1
                            cj = base + row * n_cells + col
                            shift_x = image * offset + wraps * box_length
                            if (k > 0 and cj == run_last[n_runs - 1] + 1
                                    and shift_x == x_shift[n_runs - 1]):
                                run_last[n_runs - 1] = cj
                                continue
                            if k > 0 and run_last[n_runs - 1] < c:
                                n_runs -= 1  # all of the finished run is before this cell
                            run_first[n_runs] = cj
                            run_last[n_runs] = cj
                            x_shift[n_runs] = shift_x
                            y_image_of[n_runs] = image
                            z_shift[n_runs] = z_wraps * box_length
                            n_runs += 1
                        if run_last[n_runs - 1] < c:
                            n_runs -= 1
                for i in range(start[c], start[c + 1]):  # i ascends: cells are in storage order
                    first[i] = n_pairs
                    if n_pairs + scanned_cells * most > neighbours.shape[0]:
                        neighbours = grown(neighbours, n_pairs + scanned_cells * most)
                        geometry = _grown_geometry(geometry, n_pairs + scanned_cells * most)
                        geometry_dz = grown(geometry_dz, n_pairs + scanned_cells * most)
                    # unsigned indices: numba checks a signed one for negative values
                    listed = np.uint64(n_pairs)
                    zi = at(z, i)
                    for m in range(n_runs):
                        x_image = x[i] - x_shift[m]
                        image = y_image_of[m]
                        y_image = y[i] - image * box_length
                        z_image = difference(zi, z_shift, m)
                        for j in range(np.uint64(max(start[run_first[m]], i + 1)),
                                       np.uint64(start[run_last[m] + 1])):
                            # branch-free: about a third of the candidates pass, a branch
                            # the CPU cannot predict
                            dx = x_image - x[j]
                            dy = y_image - y[j]
                            dz = difference(z_image, z, j)
                            r2 = plus_product(dx * dx + dy * dy, dz, dz)
                            neighbours[listed] = j
                            _put_geometry(geometry, listed, dx, dy, r2, image)
                            put(geometry_dz, listed, dz)
                            listed += np.uint64(r2 < rc2)
                    n_pairs = np.int64(listed)
    first[n] = n_pairs
    return neighbours, geometry, geometry_dz


@njit(cache=True, inline="always")
def list_still_valid(rc, h, shear_rate, max_displacement, time_since_build):
    """True while no pair can have entered the support h since the build."""
    d = 2.0 * max_displacement
    return (rc + d) * math.exp(-abs(shear_rate) * time_since_build) - 2.0 * d > h


def cells_per_side(box_length: float, rc: float) -> int:
    """Cells a side for :func:`build_pairs`: at least rc/2 wide where the box has room
    for the 6 a side that this needs, else at least rc wide. Half-width cells scan 5 x 5
    cells of area (rc/2)^2 instead of 3 x 3 of rc^2: 30% fewer candidates beyond rc."""
    fine = int(2.0 * box_length / rc)
    return fine if fine >= 6 else max(int(box_length / rc), 1)
