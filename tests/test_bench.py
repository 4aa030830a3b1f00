"""The benchmark's two regimes are what they claim (no timing is asserted)."""

from sph import bench


def test_kinetic_regime_rebuilds_the_list_far_more_often_than_the_calm_one():
    """The kinetic case must exercise the rebuild-every-few-steps path that it is there to
    time: at N = 16^2 over 390 steps its list lasts 1 step (measured), the calm one's 39;
    the bounds leave a factor of 2 to 5 either way."""
    calm = bench.measure(16, "calm", repeats=1, particle_steps=1e5)
    kinetic = bench.measure(16, "kinetic", repeats=1, particle_steps=1e5)
    assert kinetic["steps_per_rebuild"] <= 2 and calm["steps_per_rebuild"] >= 8
    assert calm["seconds_per_step"] > 0 and kinetic["seconds_per_step"] > 0


def test_the_figures_name_the_machine_and_the_commit(capsys):
    """Timings mean nothing without the CPU they ran on: the first line names the CPU
    model, the CPU numba compiled for (AVX2 and AVX-512 machines run other code) and the
    commit, and the table follows."""
    from sph.data.provenance import git_state, machine

    assert bench.main(["--sizes", "8", "--regimes", "calm", "--repeats", "1",
                       "--particle-steps", "1e4"]) == 0
    lines = capsys.readouterr().out.splitlines()
    cpu = machine()
    assert lines[0].startswith(f"machine: {cpu['cpu_model']} (compiled for {cpu['llvm_cpu']}")
    assert git_state()[0] in lines[0]
    assert lines[1] == "2D, kappa = 3, one thread"
    assert lines[2].split()[:3] == ["regime", "N", "us/step"]
    assert lines[3].split()[:2] == ["calm", "64"]


def test_the_3d_benchmark_times_a_3d_box_in_both_regimes():
    """``--dimension 3``: N = n_side^3 at kappa = 2 (docs/3d.md), and its kinetic case too
    rebuilds its pairs at every step: at N = 8^3 its list lasts 1 step, the calm one's 9.3
    (measured); the bounds leave a factor of 2 either way."""
    calm = bench.measure(8, "calm", repeats=1, particle_steps=1e5, dimension=3)
    kinetic = bench.measure(8, "kinetic", repeats=1, particle_steps=1e5, dimension=3)
    assert calm["N"] == kinetic["N"] == 512 and calm["kappa"] == 2.0
    assert kinetic["steps_per_rebuild"] <= 2 and calm["steps_per_rebuild"] >= 4.5, (calm, kinetic)
