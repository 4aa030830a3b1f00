"""workflow/scripts/core_use.py: the core use of a Snakemake run, from its log."""

import importlib.util
from pathlib import Path

import pytest

SCRIPT = Path(__file__).resolve().parents[1] / "workflow/scripts/core_use.py"
spec = importlib.util.spec_from_file_location("core_use", SCRIPT)
core_use = importlib.util.module_from_spec(spec)
spec.loader.exec_module(core_use)

LOG = """\
[Wed Dec 16 16:47:00 2026]
localrule warm:
    jobid: 1
[Wed Dec 16 16:47:10 2026]
Finished jobid: 1 (Rule: warm)
[Wed Dec 16 16:47:10 2026]
rule shear:
    jobid: 2
[Wed Dec 16 16:47:10 2026]
rule shear:
    jobid: 3
[Wed Dec 16 16:47:30 2026]
Finished jobid: 3 (Rule: shear)
[Wed Dec 16 16:47:50 2026]
Finished jobid: 2 (Rule: shear)
"""


def test_a_warm_up_alone_and_a_serial_tail_show_as_idle_core_time(tmp_path, capsys):
    """A warm-up of 10 s alone, two runs side by side for 20 s, one alone for 20 s more:
    50 s of wall, (10 + 2 x 20 + 20) / 50 = 1.4 cores busy, 30 s with a core idle."""
    jobs = core_use.job_intervals(LOG.splitlines())
    assert sorted(rule for rule, _, _ in jobs.values()) == ["shear", "shear", "warm"]
    wall, mean, idle = core_use.core_use(jobs, cores=2)
    assert (wall, idle) == (50.0, 30.0) and mean == pytest.approx(1.4)
    (tmp_path / "run.log").write_text(LOG)
    assert core_use.main([str(tmp_path / "run.log")]) == 0
    assert "3 jobs in 0.8 min; on average 1.40 of 2 cores busy (70%)" in capsys.readouterr().out


def test_a_log_without_jobs_is_refused_in_one_line(tmp_path, capsys):
    (tmp_path / "empty.log").write_text("Building DAG of jobs...\n")
    assert core_use.main([str(tmp_path / "empty.log")]) == 2
    assert core_use.main([str(tmp_path / "missing.log")]) == 2
    err = capsys.readouterr().err
    assert "no finished jobs" in err and "missing.log" in err and err.count("\n") == 2
