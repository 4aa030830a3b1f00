"""Tests of sph.analysis.statistics against processes with known statistics.

Correlated data come from an AR(1) process x_t = phi x_{t-1} + e_t, whose
variance sigma_x^2 = 1 / (1 - phi^2), integrated autocorrelation time
(1 + phi) / (2 (1 - phi)) and asymptotic standard error of the mean
sigma_x sqrt((1 + phi) / (1 - phi)) / sqrt(n) are exact.  All random data use
fixed seeds, so each tolerance is a statement about the estimator's spread,
given in the test's docstring.
"""

import numpy as np
import pytest
from scipy.signal import lfilter
from scipy.stats import norm

from sph.analysis.statistics import (
    PAPER_BETA,
    PAPER_G,
    BlockAverage,
    block_average,
    equilibration_cut,
    fit_stretched_exponential,
    integrated_autocorrelation_time,
    kurtosis,
    kurtosis_factors,
    kurtosis_without_each,
    mser_cut,
    radial_distribution,
    scaled_pdf,
    stretched_exponential,
    stretched_moments,
    tail_mass,
    viscosity,
)

PHI = 0.9
SIGMA_X = 1.0 / np.sqrt(1.0 - PHI**2)
TAU_INT = (1.0 + PHI) / (2.0 * (1.0 - PHI))  # 9.5


def ar1(n: int, seed: int, phi: float = PHI) -> np.ndarray:
    """Stationary AR(1) series with unit-variance Gaussian innovations."""
    innovations = np.random.default_rng(seed).standard_normal(n)
    innovations[0] /= np.sqrt(1.0 - phi**2)  # start in the stationary distribution
    return lfilter([1.0], [1.0, -phi], innovations)


def ar1_stderr(n: int, phi: float = PHI) -> float:
    """Exact asymptotic standard error of the mean of :func:`ar1`."""
    return np.sqrt((1.0 + phi) / (1.0 - phi)) / np.sqrt(1.0 - phi**2) / np.sqrt(n)


def log_grid_integral(density, upper: float) -> float:
    """Integral of an even density over [-upper, upper] on a logarithmic grid.

    Independent of the quad-based normalisation in the module: uses the
    substitution a = exp(v), so heavy tails spanning many decades are resolved.
    """
    core = np.linspace(0.0, 1.0, 10_001)
    v = np.linspace(0.0, np.log(upper), 200_001)
    tail = np.trapezoid(density(np.exp(v)) * np.exp(v), v)
    return 2.0 * (np.trapezoid(density(core), core) + tail)


def sample_stretched(n: int, beta: float, g: float, seed: int) -> np.ndarray:
    """Samples of the stretched exponential by inverse CDF on a fine grid.

    The grid reaches |a| = 200, beyond which the densities used here carry
    less than 1e-8 of the mass; the grid spacing 1e-3 makes the piecewise-linear
    CDF error negligible against the Poisson noise of the tests.
    """
    grid = np.linspace(-200.0, 200.0, 400_001)
    density = stretched_exponential(grid, beta, g)
    cdf = np.concatenate([[0.0], np.cumsum(0.5 * (density[1:] + density[:-1]) * np.diff(grid))])
    uniforms = np.random.default_rng(seed).uniform(0.0, cdf[-1], n)
    return np.interp(uniforms, cdf, grid)


# --- block_average -----------------------------------------------------------


def test_block_average_white_noise():
    """White noise: stderr equals sigma / sqrt(n) within its own error bar.

    For uncorrelated data every level estimates sigma / sqrt(n); the estimate at
    the chosen level has relative uncertainty 1 / sqrt(2 (n_blocks - 1)), so it
    must lie within 3 of its error bars (at most 3 * 18% for the fewest, 16,
    blocks; about 1% at level 0) and, as the brief requires, within 20%.
    """
    n = 2**16
    x = np.random.default_rng(1).standard_normal(n)
    result = block_average(x)
    exact = 1.0 / np.sqrt(n)
    own_error = result.stderr / np.sqrt(2.0 * (result.n_blocks - 1))
    assert isinstance(result, BlockAverage)
    assert result.plateau
    assert result.block_size * result.n_blocks <= n
    assert result.mean == pytest.approx(x.mean())
    assert abs(result.stderr - exact) <= 3.0 * own_error
    assert abs(result.stderr / exact - 1.0) < 0.20


def test_block_average_ar1_matches_exact_stderr():
    """AR(1), phi = 0.9, n = 2**16: blocking recovers the exact stderr, naive does not.

    The plateau level for tau_int = 9.5 has a few hundred blocks (relative
    uncertainty ~3-6%) plus a downward bias of order tau / block_size of a few
    per cent; over 200 seeds the rule stayed within 0.88-1.24 of the exact
    value, so 25% is a safe bound.  The naive sqrt(var / n) is smaller by
    sqrt(2 tau_int) = 4.4, so requiring the estimate to exceed it threefold
    catches an implementation that ignores correlations.
    """
    n = 2**16
    x = ar1(n, seed=2)
    result = block_average(x)
    exact = ar1_stderr(n)
    naive = x.std() / np.sqrt(n)
    assert result.plateau
    assert result.block_size > 2 * TAU_INT
    assert abs(result.stderr / exact - 1.0) < 0.25
    assert naive < 0.3 * exact
    assert result.stderr > 3.0 * naive


def test_block_average_random_walk_has_no_plateau():
    """A random walk has no finite correlation time, so no plateau can exist.

    Its blocking estimate grows by sqrt(2) per level, far beyond the error bar
    of even the 16-block level (18%); the result must say plateau=False and
    come from the largest admissible blocks (16 to 31 of them).
    """
    walk = np.cumsum(np.random.default_rng(3).standard_normal(2**14))
    result = block_average(walk)
    assert not result.plateau
    assert 16 <= result.n_blocks < 32


def test_block_average_short_and_constant_series():
    """Short series fall back to the naive estimate; constant series have stderr 0.

    With n < 2 * min_blocks there is no second level to confirm a plateau, so
    the exact naive value sqrt(var / (n - 1)) with plateau=False is expected.
    """
    short = np.random.default_rng(4).standard_normal(20)
    result = block_average(short, min_blocks=16)
    assert not result.plateau
    assert result.block_size == 1 and result.n_blocks == 20
    assert result.stderr == pytest.approx(short.std(ddof=1) / np.sqrt(20))

    constant = block_average(np.full(1000, 0.1))
    assert constant.mean == pytest.approx(0.1)
    assert constant.stderr == 0.0


@pytest.mark.parametrize(
    ("bad_input", "pattern"),
    [
        (np.array([]), r"^x is empty"),
        (np.array([1.0, np.nan, 2.0]), r"^x contains NaN"),
        (np.ones((4, 4)), r"^x must be 1-D"),
    ],
)
def test_block_average_rejects_bad_input(bad_input, pattern):
    """Empty, NaN-containing or multi-dimensional input raises ValueError naming x."""
    with pytest.raises(ValueError, match=pattern):
        block_average(bad_input)


def test_block_average_rejects_bad_min_blocks():
    """min_blocks below 2 leaves no variance to estimate; the error names it."""
    with pytest.raises(ValueError, match="min_blocks"):
        block_average(np.ones(100), min_blocks=1)


# --- integrated_autocorrelation_time -----------------------------------------


def test_integrated_autocorrelation_time_ar1():
    """AR(1), phi = 0.9, n = 2**17: tau_int = 9.5 within 15%.

    Sokal's variance estimate of tau_int is 2 (2W + 1) / n tau^2 with window
    W ~ 5 tau ~ 48, i.e. ~4% relative; the window truncates only
    phi^49 / (1 - phi) = 0.06 of the sum.  15% is about 4 standard deviations.
    """
    tau = integrated_autocorrelation_time(ar1(2**17, seed=5))
    assert tau == pytest.approx(TAU_INT, rel=0.15)


def test_integrated_autocorrelation_time_white_noise():
    """Uncorrelated samples have tau_int = 1/2 in this convention (g = 1).

    The window is W = 3 here, so the noise is sqrt(2 * 7 / n) * 0.5 ~ 0.006 for
    n = 2**15; 0.05 absolute is a wide margin yet excludes the 1 + 2 sum(rho)
    convention, which would give 1.
    """
    tau = integrated_autocorrelation_time(np.random.default_rng(6).standard_normal(2**15))
    assert tau == pytest.approx(0.5, abs=0.05)


def test_autocorrelation_time_and_blocking_agree():
    """sqrt(2 tau_int var / n) and the blocking stderr are the same quantity.

    Two independent estimators on the same AR(1) series (n = 2**16), each with a
    few per cent of statistical error, must agree within 20%; this fixes the
    factor-of-two convention of tau_int.
    """
    x = ar1(2**16, seed=7)
    from_tau = np.sqrt(2.0 * integrated_autocorrelation_time(x) * x.var() / x.size)
    assert from_tau == pytest.approx(block_average(x).stderr, rel=0.20)


def test_integrated_autocorrelation_time_rejects_bad_input():
    """NaNs and a non-positive window factor raise ValueError naming the argument."""
    with pytest.raises(ValueError, match=r"^x contains NaN"):
        integrated_autocorrelation_time(np.array([0.0, np.nan, 1.0]))
    with pytest.raises(ValueError, match=r"^c must be positive"):
        integrated_autocorrelation_time(np.ones(10), c=0.0)


# --- equilibration_cut -------------------------------------------------------

N_EQUILIBRATION = 20_000
DECAY = N_EQUILIBRATION / 50  # decay time of the transient, in samples


def test_equilibration_cut_removes_transient():
    """An exponentially decaying offset of 10 sigma_x in the first 10% is cut away.

    The offset 10 sigma_x exp(-t / 400) falls below sigma_x after 4.6% of the
    series.  The cut must discard at least 80% of the offset's integral (i.e.
    lie beyond 1.6 decay times; over 40 seeds it discarded 87-98%) and lie
    within the first 20% of the series, far from the end (the candidates reach
    50%).
    """
    x = ar1(N_EQUILIBRATION, seed=8)
    t = np.arange(N_EQUILIBRATION // 10)
    x[: t.size] += 10.0 * SIGMA_X * np.exp(-t / DECAY)
    cut = equilibration_cut(x)
    assert 1.0 - np.exp(-cut / DECAY) >= 0.80
    assert cut <= 0.20 * N_EQUILIBRATION


def test_equilibration_cut_stationary_series():
    """A stationary series keeps (almost) everything: cut within the first 5%.

    Discarding a fraction f lowers N_eff by (1 - f) while the noise of tau_int
    between overlapping segments is ~1%; over 40 seeds the cut never exceeded 3%.
    """
    cut = equilibration_cut(ar1(N_EQUILIBRATION, seed=9))
    assert cut <= 0.05 * N_EQUILIBRATION


def test_equilibration_cut_short_series():
    """Fewer than 20 samples are too few to judge: nothing is cut, even with a jump."""
    assert equilibration_cut(np.r_[np.full(5, 100.0), np.zeros(14)]) == 0


def test_equilibration_cut_rejects_bad_n_candidates():
    """n_candidates < 1 leaves nothing to choose from; the error names it."""
    with pytest.raises(ValueError, match="n_candidates"):
        equilibration_cut(np.ones(100), n_candidates=0)


# --- viscosity ---------------------------------------------------------------


def test_mser_cut_removes_early_spikes():
    """Five samples of 10 sd at the start of 1000 white-noise samples: MSER cuts all five
    and at most 45 more (var / (n - d) grows by about 1/n per sample cut, so on white
    noise it cuts little). A stationary series is cut by at most 5% of its length."""
    rng = np.random.default_rng(3)
    x = rng.standard_normal(1000)
    x[:5] += 10.0
    assert 5 <= mser_cut(x) <= 50
    assert mser_cut(rng.standard_normal(1000)) <= 50
    assert mser_cut(np.ones(3)) == 0


def test_kurtosis_factors_split_a_mixture_of_widths():
    """Gaussian rows (1000 particles, zero mean each) whose sd is 3 for the first 20 of
    200 times and 1 after: within a time the kurtosis is 3 (sampling sd about
    sqrt(24 / 2e5) = 0.01 for equal weights; tolerance 0.1); across times the factor is
    <s^4> / <s^2>^2 = (0.1 * 81 + 0.9) / (0.1 * 9 + 0.9)^2 = 2.78 (to 5%); their product is
    the pooled kurtosis to round-off. A steady width gives a factor near 1."""
    rng = np.random.default_rng(4)
    sd = np.where(np.arange(200) < 20, 3.0, 1.0)
    a = rng.standard_normal((200, 1000)) * sd[:, None]
    a -= a.mean(axis=1, keepdims=True)
    within, across = kurtosis_factors(a)
    assert within == pytest.approx(3.0, abs=0.1)
    assert across == pytest.approx(9.0 / 3.24, rel=0.05)
    assert within * across == pytest.approx(kurtosis(a.ravel()), rel=1e-9)
    assert kurtosis_factors(a[20:])[1] == pytest.approx(1.0, abs=0.01)
    with pytest.raises(ValueError, match="zero variance"):
        kurtosis_factors(np.zeros((2, 5)))


def _pair_counts(x, y, r_max, bins):
    """Histogram of the periodic minimum-image distances of all pairs, each once."""
    dx = x[:, None] - x[None, :]
    dy = y[:, None] - y[None, :]
    r = np.hypot(dx - np.round(dx), dy - np.round(dy))[np.triu_indices(x.size, 1)]
    return np.histogram(r, bins=bins, range=(0.0, r_max))[0]


def test_radial_distribution_of_an_ideal_gas_is_one_and_of_a_lattice_has_shells():
    """Uncorrelated points (400 in the unit box, 50 samples) have g = 1 in every bin:
    within 4 standard errors of the blocks and 10% (the smallest bin holds about 26
    pairs in all). A 20 x 20 square lattice has no pairs below its spacing and its first
    shell, 4 neighbours at r = dx, in the bin that holds dx (bins of 0.015 put dx = 0.05
    inside one): g = 4 N / 2 / ideal count."""
    rng = np.random.default_rng(5)
    counts = np.array([_pair_counts(rng.random(400), rng.random(400), 0.15, 15)
                       for _ in range(50)])
    g, err = radial_distribution(counts, 0.15, 400, 1.0)
    assert np.all(np.abs(g - 1.0) <= np.maximum(4 * err, 0.1))
    side = (np.arange(20) + 0.5) / 20
    x, y = (a.ravel() for a in np.meshgrid(side, side))
    lattice = _pair_counts(x, y, 0.15, 10)[None, :]
    g, err = radial_distribution(lattice, 0.15, 400, 1.0)
    assert np.all(g[:3] == 0.0) and np.isnan(err).all()
    ideal = 0.5 * 400 * 399 * np.pi * (0.06**2 - 0.045**2)
    assert g[3] == pytest.approx(400 * 4 / 2 / ideal)


def test_viscosity_recovers_input_value():
    """P_xy = -eta shear_rate + correlated noise gives back eta within its error.

    The stderr must be that of blocking P_xy itself divided by the shear rate
    (blocking is linear), and eta = 2.5 must lie within 4 stderr.
    """
    shear_rate, eta = 0.2, 2.5
    p_xy = -eta * shear_rate + 0.1 * ar1(2**14, seed=10)
    result = viscosity(p_xy, shear_rate)
    assert result.mean == pytest.approx(-p_xy.mean() / shear_rate)
    assert result.stderr == pytest.approx(block_average(p_xy).stderr / shear_rate)
    assert abs(result.mean - eta) < 4.0 * result.stderr


def test_viscosity_rejects_bad_input():
    """Zero shear rate or a NaN stress raises ValueError naming the argument."""
    with pytest.raises(ValueError, match="shear_rate"):
        viscosity(np.ones(100), 0.0)
    with pytest.raises(ValueError, match=r"^p_xy contains NaN"):
        viscosity(np.array([1.0, np.nan]), 1.0)


# --- kurtosis ----------------------------------------------------------------


def test_kurtosis_gaussian():
    """Gaussian samples (n = 1e5): kurtosis 3 within 0.1.

    The sample kurtosis of a Gaussian has standard deviation sqrt(24 / n) =
    0.015, so 0.1 is over 6 standard deviations; a Laplace-like or excess
    (minus 3) convention would be far outside.
    """
    samples = np.random.default_rng(11).normal(5.0, 2.0, 100_000)
    assert kurtosis(samples) == pytest.approx(3.0, abs=0.1)


def test_kurtosis_laplace():
    """Laplace samples (n = 2e5): kurtosis 6 within 0.3.

    For a Laplace density the asymptotic variance of the sample kurtosis is
    756 / n, a standard deviation of 0.061; 0.3 is about 5 of them.
    """
    samples = np.random.default_rng(12).laplace(1.0, 3.0, 200_000)
    assert kurtosis(samples) == pytest.approx(6.0, abs=0.3)


def test_kurtosis_rejects_constant_input():
    """Zero variance leaves the kurtosis undefined; the error names a."""
    with pytest.raises(ValueError, match=r"^a has zero variance"):
        kurtosis(np.ones(10))


def test_kurtosis_without_each_group_is_that_of_the_rest():
    """The jackknife's replicates from the groups' power sums equal the kurtosis of the
    samples left, computed directly, to 1e-12: heavy tails (Student t, 5 degrees, kurtosis
    9) about a mean of 30 standard deviations, groups of 10 to 680 samples, each shifted
    by 0.4 standard deviations more than the last. Round-off alone separates the two:
    2e-15 here, at most 2e-12 on the 1.1e6 samples of a campaign's runs."""
    rng = np.random.default_rng(5)
    a = 40.0 + rng.standard_t(5, 4000)
    group = np.repeat(np.arange(12), [10, 400, 300, 300, 330, 330, 330, 330, 330, 330, 330,
                                      680])
    a += 0.5 * group  # a group left out moves the mean: the power sums must follow it
    found = kurtosis_without_each(a, group, 12)
    expected = [kurtosis(a[group != g]) for g in range(12)]
    np.testing.assert_allclose(found, expected, rtol=1e-12, atol=0)


def test_kurtosis_without_each_refuses_an_undefined_replicate():
    """Without a group that holds every sample, or all the spread, nothing is left to
    take a kurtosis of."""
    with pytest.raises(ValueError, match="holds every sample"):
        kurtosis_without_each(np.arange(5.0), np.zeros(5, dtype=int), 2)
    with pytest.raises(ValueError, match="zero variance without one of its groups"):
        kurtosis_without_each(np.array([1.0, 1.0, 1.0, 7.0]), np.array([0, 0, 0, 1]), 2)


# --- scaled_pdf --------------------------------------------------------------


def test_scaled_pdf_normalisation_and_shape():
    """The histogram integrates to the fraction of scaled samples inside the span.

    Counts are divided by the total sample count times the bin width, so the
    integral equals the inside fraction exactly (up to rounding); for unit
    variance data and span 10 that fraction is ~1.  Bins beyond the most extreme
    sample are empty and must have pdf 0 and error 0.
    """
    samples = np.random.default_rng(13).standard_t(5, 50_000)
    centers, pdf, pdf_stderr = scaled_pdf(samples, bins=81, span=10.0)
    width = centers[1] - centers[0]
    scaled = (samples - samples.mean()) / samples.std()
    inside = np.mean(np.abs(scaled) <= 10.0)
    assert centers.shape == pdf.shape == pdf_stderr.shape == (81,)
    assert centers[0] == pytest.approx(-10.0 + width / 2)
    assert centers[-1] == pytest.approx(10.0 - width / 2)
    assert np.sum(pdf) * width == pytest.approx(inside, rel=1e-12)
    assert inside > 0.99
    empty = pdf == 0
    assert empty.any() and np.all(pdf_stderr[empty] == 0)


def test_scaled_pdf_matches_gaussian_within_poisson_errors():
    """Gaussian samples: each bin with |z| < 3 agrees with the normal density within 5 errors.

    This checks the scaling, the density normalisation and the size of the
    Poisson error together.  Over 27 bins a 5-sigma deviation is improbable
    (< 1e-4); the bias of the bin average against the centre value,
    width^2 / 24 ~ 0.3% of the peak, is below one error bar (~1%).
    """
    samples = np.random.default_rng(14).normal(-3.0, 0.5, 100_000)
    centers, pdf, pdf_stderr = scaled_pdf(samples)
    core = np.abs(centers) < 3.0
    normal = np.exp(-0.5 * centers[core] ** 2) / np.sqrt(2.0 * np.pi)
    assert np.all(np.abs(pdf[core] - normal) < 5.0 * pdf_stderr[core])


def test_scaled_pdf_rejects_bad_arguments():
    """Non-positive span or bins and constant samples raise ValueError naming the argument."""
    samples = np.random.default_rng(15).standard_normal(100)
    with pytest.raises(ValueError, match="^span"):
        scaled_pdf(samples, span=0.0)
    with pytest.raises(ValueError, match="^bins"):
        scaled_pdf(samples, bins=0)
    with pytest.raises(ValueError, match="^a has zero variance"):
        scaled_pdf(np.ones(100))


# --- stretched_exponential and its fit ---------------------------------------


@pytest.mark.parametrize(("beta", "g"), [(PAPER_BETA, PAPER_G), (10.0, 1.9)])
def test_stretched_exponential_is_normalised_and_even(beta, g):
    """The density integrates to 1 (the paper's curve and the fit's heaviest corner).

    The reference integral uses a log-spaced trapezoid rule, independent of the
    module's quad, out to |a| = 1e60 where even the beta = 10, g = 1.9 tail
    (decaying as exp(-|a|^0.1 / 79)) is exhausted; 1e-6 is far above the
    reference rule's error (~1e-9).
    """
    def density(a):
        return stretched_exponential(a, beta, g)

    assert log_grid_integral(density, 1e60) == pytest.approx(1.0, abs=1e-6)
    a = np.linspace(0.0, 50.0, 101)
    assert np.array_equal(density(a), density(-a))


def test_stretched_exponential_gaussian_limit():
    """beta = 0 is a Gaussian of variance sigma^2 / 2: exp(-a^2 / sigma^2) / (sigma sqrt(pi)).

    A closed form, so agreement to 1e-10 relative tests the numerical
    normalisation and the sigma scaling exactly.
    """
    a = np.linspace(-5.0, 5.0, 41)
    sigma = 1.7
    expected = np.exp(-(a**2) / sigma**2) / (sigma * np.sqrt(np.pi))
    np.testing.assert_allclose(stretched_exponential(a, 0.0, 1.56, sigma), expected, rtol=1e-10)


def test_stretched_exponential_rejects_non_normalisable_g():
    """For g >= 2 the exponent tends to a constant: not a density; the error names g."""
    with pytest.raises(ValueError, match="^g must be"):
        stretched_exponential(np.zeros(3), PAPER_BETA, 2.0)


@pytest.mark.parametrize(("sigma", "beta", "g"), [(1.0, PAPER_BETA, PAPER_G), (0.5, 1.0, 1.3)])
def test_fit_recovers_parameters_of_sampled_density(sigma, beta, g):
    """Fitting a histogram of 2e5 samples of the density recovers sigma, beta and g.

    The recovered values must lie within 4 reported standard errors of the truth,
    and those errors must be small (< 0.1), so the check has teeth; the second set
    differs from the fit's starting guess (1, 0.63, 1.56) in every parameter, so a
    fit that does not move fails. Both densities are heavy-tailed enough that the
    0.25-wide bins in [-10, 10] are well filled, keeping the log-Poisson and
    bin-averaging biases small.
    """
    n = 200_000
    samples = sigma * sample_stretched(n, beta, g, seed=16)
    counts, edges = np.histogram(samples, bins=81, range=(-10.0, 10.0))
    width = edges[1] - edges[0]
    centers = 0.5 * (edges[:-1] + edges[1:])
    fit = fit_stretched_exponential(centers, counts / (n * width), np.sqrt(counts) / (n * width))
    for name, truth in (("sigma", sigma), ("beta", beta), ("g", g)):
        value, error = getattr(fit, name), getattr(fit, f"{name}_err")
        assert error < 0.1 and abs(value - truth) < 4.0 * error, (name, value, error, truth)


def test_the_papers_curve_is_not_unit_variance_and_tail_masses_agree():
    """The paper's curve (sigma = 1, beta 0.63, g 1.56) has a variance of about 8.7 (the
    figure the issue states; here by quadrature); a Gaussian's mass between 5 and 10
    standard deviations is 2 (Phi(-5) - Phi(-10)) = 5.7e-7; and a histogram's
    tail_mass of 2e5 samples matches the density's within 4 Poisson errors."""
    variance, _ = stretched_moments(PAPER_BETA, PAPER_G)
    assert abs(variance - 8.7) < 0.1
    gaussian_variance, gaussian_tail = stretched_moments(0.0, 1.0, sigma=np.sqrt(2.0))
    assert abs(gaussian_variance - 1.0) < 1e-9
    assert abs(gaussian_tail - 2 * (norm.cdf(-5) - norm.cdf(-10))) < 1e-9
    n = 200_000
    samples = sample_stretched(n, PAPER_BETA, PAPER_G, seed=3)
    counts, edges = np.histogram(samples, bins=80, range=(-10.0, 10.0))
    centers = 0.5 * (edges[:-1] + edges[1:])
    measured = tail_mass(centers, counts / (n * (edges[1] - edges[0])))
    _, expected = stretched_moments(PAPER_BETA, PAPER_G)
    assert abs(measured - expected) < 4 * np.sqrt(expected / n)


def test_fit_rejects_bad_input():
    """Mismatched shapes or too few non-empty bins raise ValueError naming the arguments."""
    centers = np.linspace(-1.0, 1.0, 5)
    with pytest.raises(ValueError, match="centers, pdf and pdf_stderr"):
        fit_stretched_exponential(centers, np.ones(4), np.ones(4))
    with pytest.raises(ValueError, match="^pdf needs at least 4"):
        fit_stretched_exponential(centers, np.array([0, 0, 1.0, 1.0, 0]), np.ones(5))


def test_the_vorticity_of_a_sine_flow_on_a_lattice():
    """c_x = A sin(2 pi y / L) on the 32^2 square lattice (no shear): the SPH curl is
    -A (2 pi / L) cos(2 pi y / L), smoothed by the kernel: within 2% of that amplitude at
    kappa = 3 (h = 0.094 L against the wavelength L) and correlated above 0.999 with it."""
    from sph.analysis.fields import vorticity
    n = 32
    x, y = (g.ravel() for g in np.meshgrid((np.arange(n) + 0.5) / n, (np.arange(n) + 0.5) / n))
    cx, cy = 0.1 * np.sin(2 * np.pi * y), np.zeros_like(y)
    h = 3.0 / n
    from sph.engine.kernel import KERNELS, kernel_w0
    d = KERNELS["lucy"].w(0.0, kernel_w0("lucy", h))  # the lattice density, one particle
    q = np.hypot(*np.meshgrid(np.arange(-3, 4), np.arange(-3, 4))).ravel() / 3.0
    d += sum(KERNELS["lucy"].w(v, kernel_w0("lucy", h)) for v in q[(q > 0) & (q < 1)])
    mass = 1.0 / n**2
    omega = vorticity(x, y, cx, cy, np.full(x.size, mass * d), mass=mass, h=h, kernel="lucy",
                      box_length=1.0, shear_rate=0.0, time=0.0)
    exact = -0.1 * 2 * np.pi * np.cos(2 * np.pi * y)
    assert np.corrcoef(omega, exact)[0, 1] > 0.999
    assert np.max(np.abs(omega)) == pytest.approx(np.max(np.abs(exact)), rel=0.02)
