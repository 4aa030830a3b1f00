"""The time-step check's repeat as a sequential equivalence test (sph.campaign.sequential):
on synthetic series it stops early on equal means, stops on a known shift, and stays
undecided to its cap on a shift equal to the margin; with its futility rule it gives up a
quantity out of reach by the cap, and not one within reach; it does not wait for a
quantity that the run at dt cannot carry; its false-pass rate,
simulated, stays within that of one test at z = 2, and the futility rule never adds to
it."""

import numpy as np
import pytest
from scipy.stats import norm

from sph.analysis.point import analyse_run
from sph.analysis.verdict import MARGINS, Z, equivalent, z_for_looks
from sph.campaign import sequential
from sph.campaign.sequential import (NEEDED, EquivalentTo, decidable_by_cap, head,
                                     looks_schedule)
from sph.errors import InputError
from .test_campaign import fake_series

PARTS = (0.01, 0.02, 0.03)  # eta_kin, eta_pot, eta_diss; the margin of eta_pot is 2e-3


def _repeat(shift, looks=10, n=4000, futility=0.0, parts=PARTS, repeat_seed=2, flags=None):
    """The rule of a repeat (eta_pot moved by ``shift``) against the reference point at
    dt, and the repeat's series as it stands at look k (k = 1 ... looks - 1), n / looks
    records apart (no look before a fifth); 1000 particles' samples a time, so that the
    kurtoses are decided too. ``futility`` 0: no quantity is given up before the cap.
    ``repeat_seed`` 1 gives the repeat the reference's noise, so that its difference is
    ``shift`` at every look. ``flags``: gate flags of the reference set to other values."""
    reference = analyse_run(fake_series(parts, seed=1, particles=1000))
    for name, value in (flags or {}).items():
        reference[name][...] = value
    repeat = fake_series((parts[0], parts[1] + shift, parts[2]), seed=repeat_seed, dt_factor=0.5,
                         particles=1000)
    rule = EquivalentTo(reference, looks=looks, min_steps=int(repeat["step"][n // 5 - 1]),
                        cap=int(repeat["step"][-1]), futility=futility)
    return rule, lambda k: head(repeat, int(repeat["step"][k * (n // looks) - 1]))


def _looks(shift, looks=10, **repeat):
    """What each look of the repeat of :func:`_repeat` returns."""
    rule, at_look = _repeat(shift, looks, **repeat)
    return [rule(at_look(k)) for k in range(1, looks)]


def test_equal_means_stop_at_the_first_look():
    """Equal means, errors about 2e-5 against the margin 2e-3: decided at the first look
    after the minimum length (the second of ten)."""
    found = _looks(0.0)
    assert found[0] is None and found[1] == "equivalent", found


@pytest.mark.slow
def test_a_known_shift_stops_as_different():
    """eta_pot moved by 15% of itself (150 standard errors, beyond its 10% margin)."""
    assert _looks(3e-3)[1] == "different"


@pytest.mark.slow
def test_a_shift_on_the_margin_stays_undecided_to_the_cap():
    """eta_pot moved by exactly its margin: the interval always straddles it, and without
    the futility rule the repeat runs to its cap."""
    margin = MARGINS["eta_pot"].rel * PARTS[1]
    assert all(v is None for v in _looks(margin)), _looks(margin)


def test_a_quantity_out_of_reach_is_given_up():
    """eta_pot of 2e-4, its margin 2e-5, and the repeat with the reference's noise (no
    difference at any look): its error at the cap (2.84 x 2.2e-5) is wider than the
    margin, so neither verdict is within reach. The futility rule gives it up at the
    second look in a row that finds so (the third look), naming it; without the rule the
    repeat runs to its cap."""
    parts = (PARTS[0], 2e-4, PARTS[2])
    assert all(v is None for v in _looks(0.0, parts=parts, repeat_seed=1))
    found = _looks(0.0, futility=0.1, parts=parts, repeat_seed=1)
    assert found[:2] == [None, None] and found[2] == "undecidable by the cap: eta_pot", found


def test_a_give_up_reuses_the_look_before(monkeypatch):
    """The give-up of the out-of-reach case at the third look needs the second look's
    verdict: the rule keeps it from that call, so each look analyses its series once. A
    rule that did not see that look (a repeat resumed from its checkpoint) analyses the
    series as it stood then, and gives up alike."""
    analyses = []
    counted = lambda *args, **kwargs: analyses.append(1) or analyse_run(*args, **kwargs)
    monkeypatch.setattr(sequential, "analyse_run", counted)
    parts = (PARTS[0], 2e-4, PARTS[2])
    rule, at_look = _repeat(0.0, futility=0.1, parts=parts, repeat_seed=1)
    found = [rule(at_look(k)) for k in (1, 2, 3)]
    assert found == [None, None, "undecidable by the cap: eta_pot"], found
    assert len(analyses) == 2, analyses  # looks 2 and 3; look 1 is before the minimum
    resumed, at_look = _repeat(0.0, futility=0.1, parts=parts, repeat_seed=1)
    assert resumed(at_look(3)) == found[2]
    assert len(analyses) == 4, analyses


def test_a_quantity_the_run_at_dt_cannot_carry_is_not_waited_for():
    """eta_pot moved by exactly its margin keeps the repeat to its cap (above). Where the
    run at dt has no blocking plateau for eta_pot, no claim can read eta_pot at this point
    whatever the repeat finds: the repeat stops once the rest is decided, at the first
    look, and says what it did not wait for and why. Its verdict on eta_pot stays
    "undecided"."""
    margin = MARGINS["eta_pot"].rel * PARTS[1]
    rule, at_look = _repeat(margin, flags={"eta_pot_plateau": 0})
    assert rule.waits_for == tuple(q for q in NEEDED if q != "eta_pot")
    found = [rule(at_look(k)) for k in (1, 2)]
    assert found == [None, "equivalent; not waited for: eta_pot (at dt: no blocking plateau "
                     "for eta_pot)"], found
    check = rule.verdicts(at_look(2))
    assert int(check["timestep_verdict"].sel(component="eta_pot").min()) == 0


def test_what_the_run_at_dt_cannot_carry_at_all():
    """A run at dt that blew up carries no claim: the repeat has nothing to wait for and
    stops at its first look. One whose energy balance is undecided carries no viscosity,
    so the repeat waits only for the density and the kurtoses."""
    rule, at_look = _repeat(0.0, flags={"run_failed": 1})
    assert rule.waits_for == () and rule(at_look(1)) is None
    assert rule(at_look(2)).startswith("nothing to wait for; not waited for: eta_kin (at dt: "
                                       "blew up)")
    rule, _ = _repeat(0.0, flags={"energy_balance_ok": 0})
    assert rule.waits_for == ("rho_mean", "accel_kurtosis", "velocity_kurtosis")
    assert rule.not_carried["eta_diss"] == "energy balance undecided"


def test_a_quantity_the_cap_can_decide_is_not_given_up():
    """eta_pot of 2e-3 (margin 2e-4) moved by 0.6 of its margin, with the reference's noise:
    undecided at the first looks (2.84 sigma of the difference is half the margin at the
    second look), equivalent once that falls below 0.4 of it, and within reach all along,
    since the repeat's error falls as sqrt(records now / at the cap). So the futility
    rule, which must see that fall (a look's series carries the cap as its steps, not the
    steps so far), changes no look."""
    parts = (PARTS[0], 2e-3, PARTS[2])
    shift = 0.6 * MARGINS["eta_pot"].rel * parts[1]
    waiting = _looks(shift, parts=parts, repeat_seed=1)
    curtailed = _looks(shift, futility=0.1, parts=parts, repeat_seed=1)
    assert waiting[:3] == [None] * 3 and "equivalent" in waiting, waiting
    assert curtailed == waiting, curtailed


def test_the_chance_of_a_decision_at_the_cap():
    """decidable_by_cap, against cases whose answer is known: an error at the cap wider
    than the margin leaves only "different" (out of reach at no difference, certain far
    beyond the margin); a repeat already at its cap (shrink 1) is decided or not; with
    errors far below the margin, no difference is all but certain to pass, and a
    difference on the margin may yet be decided early (its true value may lie either
    side) but is out of reach near the cap; the sign of the difference does not matter."""
    z = z_for_looks(10)
    assert decidable_by_cap(0.0, 0.5, 1.0, 0.5, 1.0, z) < 1e-3
    assert decidable_by_cap(10.0, 0.5, 1.0, 0.5, 1.0, z) > 1 - 1e-6
    assert decidable_by_cap(0.0, 0.01, 0.01, 1.0, 1.0, z) == 1.0
    assert decidable_by_cap(1.0, 0.01, 0.01, 1.0, 1.0, z) == 0.0
    early, late = (decidable_by_cap(1.0, 0.001, 0.01, shrink, 1.0, z) for shrink in (0.3, 0.8))
    assert early > 0.1 > 0.01 > late, (early, late)
    assert decidable_by_cap(0.0, 0.01, 0.1, 0.3, 1.0, z) > 0.999
    assert decidable_by_cap(-0.7, 0.1, 0.2, 0.5, 1.0, z) == pytest.approx(
        decidable_by_cap(0.7, 0.1, 0.2, 0.5, 1.0, z))


def test_the_rule_waits_for_the_quantities_the_findings_read():
    """The repeat waits for every checked quantity a claim reads, not for the sums that
    no claim reads (eta_total, eta_energy)."""
    assert set(NEEDED) == {"eta_kin", "eta_pot", "eta_diss", "rho_mean", "accel_kurtosis",
                           "velocity_kurtosis"}


def test_the_false_pass_rate_is_that_of_one_test():
    """A repeat whose true difference is on the margin (where "equivalent" is false) and
    whose error falls as 1/sqrt(steps), looked at 9 times (10 looks, none before the
    second): the chance that any look says "equivalent" is at most that of one test at
    z = 2 (2.3%); 20000 simulated repeats, so the rate is known to +-0.2%. A z of 2 at
    every look would pass far more often. The rate grows as the errors shrink against the
    margin, since early looks can pass too: 0.4% at an error at the cap of 0.3 of the
    margin, 1.0% (the bound's worst case) at 0.01 of it."""
    rng = np.random.default_rng(7)
    looks, margin, sigma_cap, n = 10, 1.0, 0.3, 20000
    k = np.arange(2, looks + 1)
    sigma = sigma_cap * np.sqrt(looks / k)  # the error at each look
    # the running mean of independent increments: a random walk of the partial sums
    increments = rng.standard_normal((n, looks))
    walk = np.cumsum(increments, axis=1)[:, k - 1] / k  # mean of k unit-variance draws
    diff = margin + walk * sigma_cap * np.sqrt(looks)
    z = z_for_looks(looks)
    passed = np.zeros(n, bool)
    naive = np.zeros(n, bool)
    for j in range(k.size):
        passed |= np.abs(diff[:, j]) + z * sigma[j] <= margin
        naive |= np.abs(diff[:, j]) + Z * sigma[j] <= margin
    assert passed.mean() <= norm.sf(Z) + 3 * np.sqrt(norm.sf(Z) / n)
    assert naive.mean() > 1.5 * norm.sf(Z)  # the inflation the correction avoids
    precise = (walk * np.sqrt(k) <= -z).any(axis=1)  # errors << margin: |diff| + z sigma <= margin
    assert passed.mean() < precise.mean() <= norm.sf(Z) + 3 * np.sqrt(norm.sf(Z) / n)
    # with the futility rule (0.1 at two looks in a row), on the first 4000: a repeat given
    # up never passes later, and at the margin most are given up (neither verdict is
    # within reach there)
    m = 4000
    given_up, passed_futile, out_of_reach = (np.zeros(m, bool) for _ in range(3))
    for j in range(k.size):
        alive = ~given_up & ~passed_futile
        passed_futile |= alive & (np.abs(diff[:m, j]) + z * sigma[j] <= margin)
        chance = np.vectorize(decidable_by_cap)(diff[:m, j], 0.0, sigma[j],
                                                np.sqrt(k[j] / looks), margin, z)
        given_up |= alive & ~passed_futile & (chance < 0.1) & out_of_reach
        out_of_reach = chance < 0.1
    assert passed_futile.mean() <= norm.sf(Z) + 3 * np.sqrt(norm.sf(Z) / m)
    assert given_up.mean() > 0.5, given_up.mean()
    assert equivalent(0.0, 0.1, 1.0, z).word == "agrees"


def test_the_schedule_and_the_reference_are_checked():
    """Looks sit on the sample grid; the reference must be a point at dt of the same
    point of the grid, else the repeat is refused naming what differs."""
    assert looks_schedule(1100000, 100, 10) == 110000
    assert looks_schedule(2000, 20, 10) == 200
    reference = analyse_run(fake_series(PARTS, seed=1))
    rule = EquivalentTo(reference, looks=10, min_steps=0, cap=4000)
    rule.check_against({"mach": 3.0, "eta0": 1e-3, "seed": 1})
    with pytest.raises(InputError, match="eta0"):
        rule.check_against({"mach": 3.0, "eta0": 1e-2, "seed": 1})
    with pytest.raises(InputError, match="point of the run at dt"):
        EquivalentTo(analyse_run(fake_series(PARTS, dt_factor=0.5)), looks=10, min_steps=0,
                     cap=4000)
    with pytest.raises(InputError, match="futility"):
        EquivalentTo(reference, looks=10, min_steps=0, cap=4000, futility=1.0)
    assert z_for_looks(1) == pytest.approx(Z) and z_for_looks(10) == pytest.approx(2.84, abs=0.01)
