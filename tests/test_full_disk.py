"""A full disk loses nothing: every output is written whole or not at all, a run whose
final write fails keeps its checkpoint, and each case is one line naming the path and
the free space.

The disk is a small tmpfs mounted for the test (root only; skipped with the reason
elsewhere, never under CI=true, where .ci/run runs as root).
"""

import os
import subprocess
import sys

import numpy as np
import pytest

import sph
from sph.cli import main

from .test_findings import summary as paper_shaped_summary


def _mount(where) -> None:
    where.mkdir()
    run = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=1m", "tmpfs", str(where)],
                         capture_output=True, text=True)
    if run.returncode != 0:
        reason = f"cannot mount a tmpfs ({run.stderr.strip() or 'mount failed'})"
        if os.environ.get("CI") == "true":
            pytest.fail(reason)
        pytest.skip(reason)


def _fill(where, leave: int) -> None:
    """Fill the disk at ``where`` but ``leave`` bytes (a page or so more, tmpfs counts pages)."""
    with open(where / "filler", "wb", buffering=0) as f:  # unbuffered: close has nothing left
        try:
            while True:
                f.write(b"\0" * 4096)
        except OSError:
            pass
    size = (where / "filler").stat().st_size
    os.truncate(where / "filler", max(size - leave, 0))


@pytest.fixture
def disk(tmp_path):
    """A 1 MB tmpfs, unmounted at the end."""
    where = tmp_path / "disk"
    if os.geteuid() != 0:
        if os.environ.get("CI") == "true":
            pytest.fail("the full-disk tests need root under CI")
        pytest.skip("mounting a small tmpfs needs root")
    _mount(where)
    yield where
    if subprocess.run(["umount", str(where)]).returncode != 0:  # busy: a test failed mid-write
        subprocess.run(["umount", "--lazy", str(where)], check=True)


@pytest.fixture(scope="module")
def state(tmp_path_factory):
    path = tmp_path_factory.mktemp("full") / "state.nc"
    assert main(["relax", "--mach", "3", "--n-side", "12", "--quiet", "--out", str(path)]) == 0
    return path


def _one_line(err: str, *words: str) -> None:
    assert err.count("\n") == 1 and "Traceback" not in err, err
    for word in words:
        assert word in err, err


def test_a_run_whose_final_write_fails_keeps_its_checkpoint(disk, state, tmp_path, capsys):
    """The series does not fit: exit 1, one line naming the output and the free space, no
    file under its name, the checkpoint kept; once there is space the same command
    resumes from it (resumed = 1) instead of starting over."""
    out, ckpt = disk / "series.nc", tmp_path / "series.checkpoint"
    command = ["shear", str(state), "--eta0", "1e-2", "--steps", "400", "--sample-every", "20",
               "--accel-every", "100", "--checkpoint", str(ckpt), "--checkpoint-every", "200",
               "--quiet", "--out", str(out)]
    _fill(disk, leave=8192)
    capsys.readouterr()
    assert main(command) == 1
    _one_line(capsys.readouterr().err, f"cannot write {out}", "no space left", "free there")
    assert not out.exists() and ckpt.exists()
    assert [p.name for p in disk.iterdir()] == ["filler"]  # no temporary file left
    (disk / "filler").unlink()
    assert main(command) == 0
    assert sph.read_dataset(out).attrs["resumed"] == 1 and not ckpt.exists()


def test_text_outputs_are_whole_or_absent(disk, tmp_path, capsys):
    """sph findings on a full disk: exit 1, one line, and no truncated page under the name
    (the page used to stand there cut at 8192 bytes)."""
    summary = tmp_path / "summary.nc"
    ds = paper_shaped_summary().assign_attrs(sph_kind="summary")
    ds.assign(eta_energy=ds["eta_total"]).to_netcdf(summary)
    _fill(disk, leave=4096)  # the lock fits, the page does not
    capsys.readouterr()
    page = disk / "findings.html"
    assert main(["findings", str(summary), "--out", str(page)]) == 1
    _one_line(capsys.readouterr().err, f"cannot write {page}", "free there")
    assert sorted(p.name for p in disk.iterdir()) == ["filler"]


def test_the_time_step_check_writes_both_files_or_neither(disk, state, tmp_path, capsys):
    """Its table does not fit: exit 1, one line, and neither the table nor the .nc."""
    points = []
    for factor in (1.0, 0.5):
        series, point = tmp_path / f"s{factor}.nc", tmp_path / f"p{factor}.nc"
        assert main(["shear", str(state), "--eta0", "1e-2", "--steps", "400", "--sample-every",
                     "20", "--accel-every", "100", "--dt-factor", str(factor), "--quiet",
                     "--no-checkpoint", "--out", str(series)]) == 0
        assert main(["analyse", str(series), "--out", str(point)]) == 0
        points.append(str(point))
    _fill(disk, leave=8192)  # the two locks fit, the files do not
    capsys.readouterr()
    assert main(["timestep-check", *points, "--dt-factor", "0.5", "--out",
                 str(disk / "check.nc"), "--csv", str(disk / "check.csv")]) == 1
    _one_line(capsys.readouterr().err, "cannot write", "free there")
    assert sorted(p.name for p in disk.iterdir()) == ["filler"]


def test_a_lock_that_cannot_be_written_is_refused_and_removed(disk, capsys):
    """No byte left for the lock's holder line: exit 1, one line naming the lock, and no
    stale lock file."""
    _fill(disk, leave=0)
    capsys.readouterr()
    assert main(["relax", "--mach", "3", "--n-side", "8", "--quiet", "--out",
                 str(disk / "state.nc")]) == 1
    _one_line(capsys.readouterr().err, "cannot write its lock", "free there")
    assert sorted(p.name for p in disk.iterdir()) == ["filler"]


def test_standard_output_on_a_full_device_is_one_line(state):
    """sph info F > /dev/full: exit 1 and one line, no traceback."""
    with open("/dev/full", "w") as full:
        run = subprocess.run([sys.executable, "-m", "sph", "info", str(state)], stdout=full,
                             stderr=subprocess.PIPE, text=True)
    assert run.returncode == 1
    _one_line(run.stderr, "cannot write to standard output")


def test_a_figure_that_does_not_fit_leaves_no_file(disk):
    """A figure's write fails: no partial PNG under its name."""
    import matplotlib.pyplot as plt

    from sph.campaign.figures import save
    from sph.errors import WriteFailed

    fig, ax = plt.subplots()
    ax.plot(np.arange(10))
    _fill(disk, leave=0)
    with pytest.raises(WriteFailed, match="cannot write"):
        save(fig, [disk / "fig.png"])
    assert sorted(p.name for p in disk.iterdir()) == ["filler"]
