"""The records of a sheared run and the series they make: the stress parts and the
other observables in time, acceleration and velocity samples, pair counts (for g(r)),
the mean velocity profile, field snapshots (the names: :mod:`sph.data.contract`)."""

import math

import numpy as np
import xarray as xr

from ..data.contract import RDF_BINS, SERIES_VARIABLES, SNAPSHOT_FIELDS
from ..engine.timestep import flow_limit, force_limit, friction_limit


class ShearRecords:
    """The records of a sheared run: window means, a_x and c_x samples, pair counts,
    snapshots, and the smallest force, flow and friction limits of dt met."""

    def __init__(self, n_records: int, n_particles: int, profile_bins: int,
                 saved: dict | None = None):
        self.series = {name: np.full(n_records, np.nan) for name in SERIES_VARIABLES}
        self.profile = np.full((n_records, profile_bins), np.nan)
        self.done = 0
        self.n_particles = n_particles
        self.accel, self.velocity, self.accel_time, self.pair_counts = [], [], [], []
        self.snapshots, self.snapshot_time = [], []
        self.dt_force_min = math.inf
        self.dt_flow_min = math.inf
        self.dt_friction_min = math.inf
        if saved is not None:
            for name in SERIES_VARIABLES:
                self.series[name][:] = saved[f"record_{name}"]
            self.profile[:] = saved["record_profile"]
            self.done = int(saved["records_done"])
            self.accel = list(saved["accel"])
            self.velocity = list(saved["velocity"])
            self.accel_time = list(saved["accel_time"])
            self.pair_counts = list(saved["pair_counts"])
            self.snapshots = list(saved["snapshots"])
            self.snapshot_time = list(saved["snapshot_time"])
            self.dt_force_min = float(saved["dt_force_min"])
            self.dt_flow_min = float(saved["dt_flow_min"])
            self.dt_friction_min = float(saved.get("dt_friction_min", math.inf))

    def _arrays(self):
        n, f = self.n_particles, len(SNAPSHOT_FIELDS)
        return (np.array(self.accel, np.float32).reshape(-1, n),
                np.array(self.velocity, np.float32).reshape(-1, n), np.array(self.accel_time),
                np.array(self.pair_counts, np.int32).reshape(-1, RDF_BINS),
                np.array(self.snapshots).reshape(-1, f, n), np.array(self.snapshot_time))

    def save(self) -> dict:
        accel, velocity, accel_time, pair_counts, snapshots, snapshot_time = self._arrays()
        return {**{f"record_{k}": v for k, v in self.series.items()},
                "record_profile": self.profile, "records_done": self.done,
                "accel": accel, "velocity": velocity, "accel_time": accel_time,
                "pair_counts": pair_counts, "snapshots": snapshots,
                "snapshot_time": snapshot_time, "dt_force_min": self.dt_force_min,
                "dt_flow_min": self.dt_flow_min, "dt_friction_min": self.dt_friction_min}

    def meet_limits(self, h: float, a_max: float, c_max: float, friction_rate: float) -> None:
        """Keep the smallest force, flow and friction limits of dt [time] met: those of the
        largest acceleration, peculiar speed and friction rate now."""
        self.dt_force_min = min(self.dt_force_min, force_limit(h, a_max))
        self.dt_flow_min = min(self.dt_flow_min, flow_limit(h, c_max))
        self.dt_friction_min = min(self.dt_friction_min, friction_limit(friction_rate))

    def limit_attrs(self, dt: float) -> dict:
        """The limits met, and whether ``dt`` stayed within them (1) or not (0)."""
        return {"dt_limit_force_min": self.dt_force_min, "dt_limit_flow_min": self.dt_flow_min,
                "dt_limit_friction_min": self.dt_friction_min,
                "dt_within_run_limits": int(dt <= min(self.dt_force_min, self.dt_flow_min,
                                                      self.dt_friction_min))}

    def record_window(self, values: dict, y: np.ndarray, cx: np.ndarray,
                      box_length: float) -> None:
        """The means ``values`` over a window and, at its end, the mean peculiar c_x in
        each slab of y: the deviation of <v_x>(y) from the imposed shear_rate (y - L/2)."""
        for name in SERIES_VARIABLES:
            self.series[name][self.done] = values[name]
        bins = self.profile.shape[1]
        slab = np.minimum((y * (bins / box_length)).astype(np.int64), bins - 1)
        self.profile[self.done] = (np.bincount(slab, cx, bins)
                                   / np.maximum(np.bincount(slab, minlength=bins), 1))
        self.done += 1

    def record_samples(self, ax: np.ndarray, cx: np.ndarray, distances: np.ndarray,
                       time: float, h: float) -> None:
        """a_x and c_x of every particle (by label) at ``time``, and the histogram of the
        pair distances inside h, RDF_BINS bins over [0, h]."""
        self.accel.append(ax.astype(np.float32))
        self.velocity.append(cx.astype(np.float32))
        self.accel_time.append(time)
        self.pair_counts.append(np.histogram(distances, bins=RDF_BINS, range=(0.0, h))[0])

    def record_snapshot(self, fields: np.ndarray, time: float) -> None:
        """The SNAPSHOT_FIELDS of every particle (by label) at ``time``."""
        self.snapshots.append(fields)
        self.snapshot_time.append(time)

    def dataset(self, sample_every: int, dt: float, box_length: float, h: float) -> xr.Dataset:
        k = self.done
        times = (np.arange(k) + 1) * sample_every * dt
        bins = self.profile.shape[1]
        ds = xr.Dataset(coords={
            "time": ("time", times, {
                "units": "time", "long_name": "end of the averaging window of sample_every steps"}),
            "y_slab": ("y_slab", (np.arange(bins) + 0.5) * box_length / bins, {
                "units": "length", "long_name": "centre of the slab in y"})})
        for name, (long_name, units) in SERIES_VARIABLES.items():
            ds[name] = ("time", self.series[name][:k], {"long_name": long_name, "units": units,
                                                        "cell_methods": "time: mean"})
        ds["step"] = ("time", (np.arange(k) + 1) * sample_every)
        ds["vx_deviation"] = (("time", "y_slab"), self.profile[:k], {
            "long_name": "mean of c_x = v_x - shear_rate (y - L/2) over the particles of a slab, "
                         "at the end of each record window", "units": "length time-1"})
        accel, velocity, accel_time, pair_counts, snapshots, snapshot_time = self._arrays()
        ds["accel_x"] = ("sample", accel.ravel(), {
            "long_name": "x acceleration of every particle, every accel_every steps",
            "units": "length time-2", "normalised": 0})
        ds["velocity_x"] = ("sample", velocity.ravel(), {
            "long_name": "peculiar velocity c_x = v_x - shear_rate (y - L/2) of every particle, "
                         "every accel_every steps", "units": "length time-1", "normalised": 0})
        ds["sample_time"] = ("sample", np.repeat(accel_time, self.n_particles), {"units": "time"})
        edges = np.linspace(0.0, h, RDF_BINS + 1)
        ds["pair_count"] = (("rdf_time", "r_bin"), pair_counts, {
            "long_name": "pairs (each once) with r_ij in the bin, every accel_every steps "
                         f"({RDF_BINS} bins over [0, h])"})
        ds = ds.assign_coords(rdf_time=("rdf_time", accel_time, {"units": "time"}),
                              r_bin=("r_bin", 0.5 * (edges[1:] + edges[:-1]), {
                                  "units": "length", "long_name": "centre of the bin of r_ij"}))
        if snapshot_time.size:
            for f, name in enumerate(SNAPSHOT_FIELDS):
                ds[f"snapshot_{name}"] = (("snapshot", "particle"), snapshots[:, f, :])
            ds = ds.assign_coords(snapshot_time=("snapshot", snapshot_time))
        return ds
