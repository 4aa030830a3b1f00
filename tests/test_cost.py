"""A campaign's cost from its benchmark files (sph.campaign.cost), on a made-up tree."""

import os

import pytest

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
    assert table.splitlines()[0] == "kind,jobs,core_seconds" and '"all",4,232' in table
    assert "core-hours" in cost_summary(cost) and cost["cpu"] in cost_summary(cost)


def test_the_command_writes_the_table_and_refuses_what_is_no_folder(tmp_path, capsys):
    _job(tmp_path / "bench", "summarize.tsv", 2.0, 1000.0)
    assert main(["cost", str(tmp_path / "bench"), "--out", str(tmp_path / "cost.csv")]) == 0
    assert '"all",1,2' in (tmp_path / "cost.csv").read_text()
    assert main(["cost", str(tmp_path / "none"), "--out", str(tmp_path / "x.csv")]) == 2
    assert "is not a folder of benchmark files" in capsys.readouterr().err
    assert not (tmp_path / "x.csv").exists()
