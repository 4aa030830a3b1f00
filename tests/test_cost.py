"""A campaign's cost from its benchmark files (sph.campaign.cost), on a made-up tree."""

import os

import pytest
import xarray as xr

from sph.campaign.cost import campaign_cost, cost_csv, cost_summary
from sph.cli import main

HEADER = "s\th:m:s\tmax_rss\tmax_vms\tmax_uss\tmax_pss\tio_in\tio_out\tmean_load\tcpu_time\n"


def _job(root, relative, seconds, end):
    path = root / relative
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(HEADER + f"{seconds}\t0:00:00\t1\t1\t1\t1\t0\t0\t99\t{seconds}\n")
    os.utime(path, (end, end))


def test_the_cost_adds_the_jobs_by_kind(tmp_path):
    """Two runs at dt (100 s each, side by side), a repeat of 30 s after one of them and an
    analysis of 2 s: 232 core-s over the 132 s from the first start to the last end, 1.76
    cores busy; the kinds are the rule, and for a run its Mach number and dt."""
    run = "shear/lucy/espanol-revenga/summation/n32/kappa3/ma3/eta0.0001"
    _job(tmp_path, f"{run}/dt1_seed1.tsv", 100.0, 1100.0)
    _job(tmp_path, f"{run.replace('ma3', 'ma0.1')}/dt1_seed1.tsv", 100.0, 1100.0)
    _job(tmp_path, f"{run}/dt0.5_seed1.tsv", 30.0, 1130.0)
    _job(tmp_path, "summarize.tsv", 2.0, 1132.0)
    cost = campaign_cost(tmp_path)
    assert cost["jobs"] == 4 and cost["core_seconds"] == pytest.approx(232.0)
    assert cost["wall_seconds"] == pytest.approx(132.0)
    assert cost["cores_busy"] == pytest.approx(232 / 132)
    assert cost["kinds"]["shear, Ma 3, at dt"] == (1, 100.0)
    assert cost["kinds"]["shear, Ma 3, repeat at a smaller dt"] == (1, 30.0)
    assert cost["kinds"]["summarize"] == (1, 2.0)
    table = cost_csv(cost)
    assert table.splitlines()[0] == "kind,jobs,core_seconds,steps,us_per_step"
    assert '"all",4,232,,' in table and '"summarize",1,2,,' in table
    assert cost["steps"] == {} and cost["step_us"] == {}  # no series beside the benchmarks
    assert "core-hours" in cost_summary(cost) and cost["cpu"] in cost_summary(cost)
    assert "µs" not in cost_summary(cost)


def _series(root, relative, steps_run, rebuilds):
    """A run's series as the workflow leaves it beside the benchmarks: its attributes only."""
    path = root / relative
    path.parent.mkdir(parents=True, exist_ok=True)
    attrs = {"neighbour_rebuilds": rebuilds} | ({} if steps_run is None else
                                                {"steps_run": steps_run})
    xr.Dataset(attrs=attrs).to_netcdf(path)


def test_the_cost_gives_the_steps_of_the_runs_and_what_a_step_cost(tmp_path):
    """With the series beside the benchmarks: the steps of each kind of run and its µs a
    step, and the median µs a step of the runs at dt in each regime (kinetic: the pairs
    built at more than half of the steps). A run without its series, or whose series is
    not complete (no steps_run) or not netCDF, counts in the core-seconds only."""
    bench = tmp_path / "benchmarks"
    run = "lucy/espanol-revenga/summation/n32/kappa3/ma3/eta{}"
    for eta0, seconds, rebuilds in (("0.0001", 300.0, 1_000_000), ("0.01", 170.0, 8_000),
                                    ("0.1", 190.0, 7_000), ("1", 151.0, 9_000)):
        _job(bench, f"shear/{run.format(eta0)}/dt1_seed1.tsv", seconds, 2000.0)
        _series(tmp_path, f"shear/{run.format(eta0)}/dt1_seed1.nc", 1_000_000, rebuilds)
    _job(bench, f"shear/{run.format('0.1')}/dt0.5_seed1.tsv", 40.0, 2100.0)
    _series(tmp_path, f"shear/{run.format('0.1')}/dt0.5_seed1.nc", 200_000, 1_500)
    _job(bench, f"shear/{run.format('0.3')}/dt1_seed1.tsv", 99.0, 2000.0)  # no series
    _job(bench, f"shear/{run.format('1')}/dt0.5_seed1.tsv", 9.0, 2100.0)
    _series(tmp_path, f"shear/{run.format('1')}/dt0.5_seed1.nc", None, 10)  # failed
    _job(bench, f"shear/{run.format('3')}/dt1_seed1.tsv", 1.0, 2000.0)
    broken = tmp_path / f"shear/{run.format('3')}/dt1_seed1.nc"
    broken.parent.mkdir(parents=True)
    broken.write_text("not netCDF")
    cost = campaign_cost(bench)
    assert cost["steps"] == {"shear, Ma 3, at dt": (4_000_000, 811.0),
                             "shear, Ma 3, repeat at a smaller dt": (200_000, 40.0)}
    assert cost["step_us"] == {"calm": pytest.approx(170.0), "kinetic": pytest.approx(300.0)}
    table = cost_csv(cost).splitlines()
    assert table[0] == "kind,jobs,core_seconds,steps,us_per_step"
    # the runs without a complete series count in the core-seconds, not in the µs a step
    assert '"shear, Ma 3, at dt",6,911,4000000,203' in table
    assert '"shear, Ma 3, repeat at a smaller dt",2,49,200000,200' in table
    assert "170 µs a calm step and 300 µs a kinetic step" in cost_summary(cost)


def test_the_command_writes_the_table_and_refuses_what_is_no_folder(tmp_path, capsys):
    _job(tmp_path / "bench", "summarize.tsv", 2.0, 1000.0)
    assert main(["cost", str(tmp_path / "bench"), "--out", str(tmp_path / "cost.csv")]) == 0
    assert '"all",1,2' in (tmp_path / "cost.csv").read_text()
    assert main(["cost", str(tmp_path / "none"), "--out", str(tmp_path / "x.csv")]) == 2
    assert "is not a folder of benchmark files" in capsys.readouterr().err
    assert not (tmp_path / "x.csv").exists()
