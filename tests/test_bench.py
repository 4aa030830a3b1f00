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
