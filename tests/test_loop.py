"""The run loop that the relaxation, the sheared run and the shear wave share."""

import io

import numpy as np
import pytest

import sph
from sph.engine.integrate import Integrator
from sph.run.checkpoint import Checkpointer
from sph.run.progress import Progress
from sph.run.wave import shear_wave


class Killed(Exception):
    """The run dies without a chance to save, as under SIGKILL."""


def test_a_wave_killed_and_resumed_ends_as_the_uninterrupted_one(relaxed_small_ma3, tmp_path,
                                                                monkeypatch):
    """The shear wave runs through the loop too: killed in its fifth block of 10 steps
    (its last checkpoint, every 20 steps, is from the fourth), the same run resumes
    from that checkpoint and records the same amplitudes, bit for bit."""
    params = sph.state_params(relaxed_small_ma3, eta0=1e-2)
    run = dict(decay_times=0.2, sample_every=10, max_steps=400, progress=False)
    whole = shear_wave(relaxed_small_ma3, params, **run)
    original, blocks, dies_in = Integrator.advance, [], {"block": 5}

    def counted(self, n_steps, dt):
        blocks.append(n_steps)
        if len(blocks) == dies_in["block"]:
            raise Killed
        return original(self, n_steps, dt)

    path = tmp_path / "wave.checkpoint"
    monkeypatch.setattr(Integrator, "advance", counted)
    with pytest.raises(Killed):
        shear_wave(relaxed_small_ma3, params, checkpoint=Checkpointer(path, every_steps=20),
                   **run)
    assert path.exists()
    blocks.clear()
    dies_in["block"] = None
    resumed = shear_wave(relaxed_small_ma3, params,
                         checkpoint=Checkpointer(path, every_steps=20), **run)
    n_blocks = whole.time.size - 1
    assert n_blocks > 6 and len(blocks) == n_blocks - 4  # it went on from step 40
    for name in ("amplitude_sin", "amplitude_cos"):
        assert np.array_equal(resumed[name].values, whole[name].values), name
    assert resumed.attrs["config_sha256"] == whole.attrs["config_sha256"]


def test_the_last_progress_line_is_written_once():
    """A run that reaches its total has said so in its last line; one that stops before
    it (a relaxation, a run to a target precision) ends with a line of what it ran."""
    out = io.StringIO()
    report = Progress(100, "run", stream=out)
    report.update(100)
    report.finish(100)
    assert out.getvalue().count("100/100 steps") == 1
    early = io.StringIO()
    report = Progress(100, "run", stream=early)
    report.update(40)
    report.finish(40)
    assert early.getvalue().splitlines()[-1].startswith("run: 40/40 steps (100%)")
