"""Statistics for SPH shear-flow time series and acceleration distributions.

The simulations write time series (e.g. the shear stress P_xy) that are strongly
correlated in time, so naive error bars are far too small.  This module turns
them into numbers with honest uncertainties:

* error bars of time averages by Flyvbjerg-Petersen blocking
  (:func:`block_average`) and the integrated autocorrelation time
  (:func:`integrated_autocorrelation_time`);
* removal of the initial transient by Chodera's automated equilibration
  detection (:func:`equilibration_cut`) or, for the acceleration samples, by the
  marginal standard error rule (:func:`mser_cut`);
* the shear viscosity eta = -<P_xy> / shear_rate (:func:`viscosity`);
* the acceleration statistics of Ellero, Espanol & Adams, Phys. Rev. E 82,
  046702 (2010): kurtosis, the unit-variance PDF and the stretched-exponential
  form used there (:func:`kurtosis`, :func:`kurtosis_factors`, :func:`scaled_pdf`,
  :func:`stretched_exponential`, :func:`fit_stretched_exponential`, :func:`stretched_moments`,
  :func:`tail_mass`);
* the radial distribution function g(r) from pair counts (:func:`radial_distribution`);
* the decay rate of a shear wave, with a check that it decays rather than
  rings (:func:`fit_decay`);
* the mean velocity profile under shear against the imposed one
  (:func:`velocity_profile`).

All functions take plain float numpy arrays (1-D series; the profile records
2-D) and do no I/O.
"""

import math
from dataclasses import dataclass

import numpy as np
from scipy.integrate import quad
from scipy.optimize import curve_fit

# Shape parameters of the stretched exponential in Fig. 2 of Ellero et al. (2010);
# also the starting guess of the fit.
PAPER_BETA = 0.63
PAPER_G = 1.56

# Upper bound on g in the fit.  The density is normalisable only for g < 2; near
# 2 its tail exp(-|a|^(2-g) / beta^g) is so heavy that the normalisation runs out
# of floating-point range (at g = 1.9, beta = 10 the mass extends to |a| ~ 1e47).
_FIT_G_MAX = 1.9
_FIT_BETA_MAX = 10.0
_FIT_SIGMA_MIN, _FIT_SIGMA_MAX = 0.05, 5.0


@dataclass(frozen=True)
class BlockAverage:
    """Mean of a correlated series with its blocking standard error.

    ``block_size`` is the number of samples per block and ``n_blocks`` the
    number of blocks at the level the error was taken from.  ``plateau`` is
    False when no plateau was found: the error then comes from the largest
    blocks (or from the raw samples for short series) and is a lower bound.
    """

    mean: float
    stderr: float
    block_size: int
    n_blocks: int
    plateau: bool


def _as_series(values: np.ndarray, name: str) -> np.ndarray:
    """Return ``values`` as a finite, non-empty 1-D float array or raise ValueError."""
    series = np.asarray(values, dtype=float)
    if series.ndim != 1:
        raise ValueError(f"{name} must be 1-D, got shape {series.shape}")
    if series.size == 0:
        raise ValueError(f"{name} is empty")
    if not np.all(np.isfinite(series)):
        raise ValueError(f"{name} contains NaN or infinite values")
    return series


def _blocking_levels(x: np.ndarray, min_blocks: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Standard error of the mean, its uncertainty and block count per blocking level.

    Level k averages 2**k consecutive samples (a trailing odd sample is dropped
    at each halving).  With n_k blocks of variance c0 (1/n_k normalisation),
    se_k = sqrt(c0 / (n_k - 1)) and its uncertainty is se_k / sqrt(2 (n_k - 1))
    (Flyvbjerg & Petersen, J. Chem. Phys. 91, 461 (1989)).  Levels
    are generated while n_k >= min_blocks.
    """
    stderrs, stderr_errors, block_counts = [], [], []
    blocks = x
    while blocks.size >= min_blocks:
        n_k = blocks.size
        stderr = np.sqrt(blocks.var() / (n_k - 1))
        stderrs.append(stderr)
        stderr_errors.append(stderr / np.sqrt(2.0 * (n_k - 1)))
        block_counts.append(n_k)
        paired = 2 * (n_k // 2)
        blocks = 0.5 * (blocks[0:paired:2] + blocks[1:paired:2])
    return np.array(stderrs), np.array(stderr_errors), np.array(block_counts)


def block_average(x: np.ndarray, min_blocks: int = 16) -> BlockAverage:
    """Mean of a time-correlated series and its standard error by blocking.

    Flyvbjerg-Petersen blocking (J. Chem. Phys. 91, 461 (1989)): the series is
    repeatedly halved by averaging neighbouring pairs.  At level k (blocks of
    2**k samples, n_k blocks) the standard error estimate is
    se_k = sqrt(var_k / (n_k - 1)) with uncertainty d_k = se_k / sqrt(2 (n_k - 1)).
    se_k rises with k until the blocks are longer than the correlation time,
    then stays flat within noise.  Only levels with n_k >= ``min_blocks`` are
    used.

    Plateau rule: the chosen level is the smallest k for which neither of the
    next two levels (k+1 and k+2, those that exist) exceeds it by more than its
    own error bar, i.e. se_j <= se_k + d_j.  At least one larger level must
    exist to confirm the plateau.  Comparing with the next two levels, not just
    one, guards against stopping on a single downward fluctuation in the rising
    part; not comparing with all larger levels keeps the noisy few-block levels
    from vetoing a converged one.  If no level qualifies, the estimate of the
    largest blocks is returned with ``plateau=False`` (a lower bound).

    Series shorter than ``2 * min_blocks`` give the naive sqrt(var / (n - 1))
    with ``plateau=False`` (NaN for a single sample); a constant series gives
    stderr 0.  The mean is always that of all samples.
    """
    series = _as_series(x, "x")
    if min_blocks < 2:
        raise ValueError(f"min_blocks must be at least 2, got {min_blocks}")
    n = series.size
    mean = float(series.mean())
    if n < 2 * min_blocks:
        naive = float(np.sqrt(series.var() / (n - 1))) if n > 1 else float("nan")
        return BlockAverage(mean, naive, block_size=1, n_blocks=n, plateau=False)
    if np.all(series == series[0]):
        return BlockAverage(mean, 0.0, block_size=1, n_blocks=n, plateau=True)

    stderrs, stderr_errors, block_counts = _blocking_levels(series, min_blocks)
    n_levels = stderrs.size
    chosen, plateau = n_levels - 1, False
    for level in range(n_levels - 1):
        later = slice(level + 1, min(level + 3, n_levels))
        if np.all(stderrs[later] <= stderrs[level] + stderr_errors[later]):
            chosen, plateau = level, True
            break
    return BlockAverage(
        mean=mean,
        stderr=float(stderrs[chosen]),
        block_size=2**chosen,
        n_blocks=int(block_counts[chosen]),
        plateau=plateau,
    )


def half_difference(x: np.ndarray) -> tuple[float, float]:
    """Mean of the second half of ``x`` minus that of the first, and its standard error.

    A test for drift: each half's error comes from :func:`block_average`, and the
    halves are taken as independent (they are, once each is many correlation
    times long). NaN error for fewer than 4 samples.
    """
    series = _as_series(x, "x")
    if series.size < 4:
        return float("nan"), float("nan")
    half = series.size // 2
    first, second = block_average(series[:half]), block_average(series[-half:])
    return second.mean - first.mean, float(np.hypot(first.stderr, second.stderr))


def _autocorrelation(series: np.ndarray) -> np.ndarray:
    """Normalised autocorrelation rho(t), t = 0..n-1, by zero-padded FFT.

    Uses the biased estimator C(t) = sum_s dx_s dx_{s+t} / n, which is positive
    semi-definite; rho(t) = C(t) / C(0).  The series must not be constant.
    """
    n = series.size
    fft_size = 1 << int(np.ceil(np.log2(2 * n)))
    transform = np.fft.rfft(series - series.mean(), n=fft_size)
    covariance = np.fft.irfft(transform * np.conj(transform), n=fft_size)[:n]
    return covariance / covariance[0]


def integrated_autocorrelation_time(x: np.ndarray, c: float = 5.0) -> float:
    """Integrated autocorrelation time tau_int in units of the sample spacing.

    Convention: tau_int = 1/2 + sum_{t>=1} rho(t), so that the standard error
    of the mean is sqrt(2 tau_int var / n) and g = 2 tau_int is the statistical
    inefficiency (tau_int = 1/2 for uncorrelated samples).  rho is computed by
    FFT and the sum is truncated with Sokal's automatic window: the smallest
    W >= 1 with W >= c * tau_int(W), where tau_int(W) = 1/2 + sum_{t=1}^{W} rho(t)
    (A. D. Sokal, "Monte Carlo methods in statistical mechanics: foundations and
    new algorithms", Cargese lectures, 1996).
    If no such W exists (series too short) the full sum is used.  A constant
    series returns 1/2.
    """
    series = _as_series(x, "x")
    if c <= 0:
        raise ValueError(f"c must be positive, got {c}")
    if np.all(series == series[0]):
        return 0.5
    tau_by_window = np.cumsum(_autocorrelation(series)) - 0.5
    windows = np.arange(series.size)
    satisfied = (windows >= 1) & (windows >= c * tau_by_window)
    window = int(np.argmax(satisfied)) if satisfied.any() else series.size - 1
    return float(tau_by_window[window])


def equilibration_cut(x: np.ndarray, n_candidates: int = 50) -> int:
    """Index of the first sample to keep after discarding the initial transient.

    Automated equilibration detection (J. D. Chodera, J. Chem. Theory Comput.
    12, 1799 (2016)): for candidate cuts t0 evenly spaced over the first half
    of the series, the effective number of uncorrelated samples of the kept
    part is N_eff(t0) = (n - t0) / g(t0), with g = max(1, 2 tau_int(x[t0:])) the
    statistical inefficiency (:func:`integrated_autocorrelation_time`).  A
    transient inflates the variance and correlation time of any segment that
    contains it, so the t0 maximising N_eff is returned (the earliest one on
    ties).  Series shorter than 20 samples return 0.
    """
    series = _as_series(x, "x")
    if n_candidates < 1:
        raise ValueError(f"n_candidates must be at least 1, got {n_candidates}")
    n = series.size
    if n < 20:
        return 0
    candidates = np.unique(np.linspace(0, n // 2, n_candidates).round().astype(int))
    effective_samples = [
        (n - t0) / max(1.0, 2.0 * integrated_autocorrelation_time(series[t0:]))
        for t0 in candidates
    ]
    return int(candidates[int(np.argmax(effective_samples))])


def mser_cut(x: np.ndarray) -> int:
    """Index of the first sample to keep by the marginal standard error rule (MSER,
    White, Simulation 69, 323, 1997): the cut d over the first half that minimises
    var(x[d:]) / (n - d).

    It weighs the variance of what is kept, not its correlation time as
    :func:`equilibration_cut` does, so a few large early samples are cut even in a
    strongly correlated series (at Ma 0.1, eta0 = 0.1 Chodera's cut on the mean square
    a_x was 0 while the first sample was 4.6 times the later rms). Series shorter than
    4 samples return 0.
    """
    series = _as_series(x, "x")
    n = series.size
    if n < 4:
        return 0
    # variance of every tail x[d:] from running sums taken from the end
    tail_sum = np.cumsum(series[::-1])[::-1]
    tail_square = np.cumsum((series**2)[::-1])[::-1]
    kept = n - np.arange(n)
    variance = np.maximum(tail_square / kept - (tail_sum / kept) ** 2, 0.0)
    half = n // 2 + 1
    return int(np.argmin((variance / kept)[:half]))


def viscosity(p_xy: np.ndarray, shear_rate: float) -> BlockAverage:
    """Shear viscosity eta = -<P_xy> / shear_rate with its blocking standard error.

    The sign convention is that of Ellero et al. (2010), where a positive
    viscosity gives a negative mean shear stress P_xy under positive shear.
    The error is that of :func:`block_average` applied to -P_xy / shear_rate.
    """
    series = _as_series(p_xy, "p_xy")
    if not np.isfinite(shear_rate) or shear_rate == 0:
        raise ValueError(f"shear_rate must be finite and non-zero, got {shear_rate}")
    return block_average(-series / shear_rate)


def kurtosis(a: np.ndarray) -> float:
    """Kurtosis <da^4> / <da^2>^2 of the samples about their mean (Gaussian = 3).

    Ellero et al. (2010) use it to quantify the non-Gaussian, heavy-tailed
    acceleration statistics of the SPH particles.
    """
    samples = _as_series(a, "a")
    deviations = samples - samples.mean()
    second_moment = np.mean(deviations**2)
    if second_moment == 0:
        raise ValueError("a has zero variance; its kurtosis is undefined")
    return float(np.mean(deviations**4) / second_moment**2)


def kurtosis_without_each(a: np.ndarray, group: np.ndarray, n_groups: int) -> np.ndarray:
    """The :func:`kurtosis` of ``a`` without the samples of each group in turn (the
    jackknife's replicates; ``group`` in [0, n_groups) for each sample), from each
    group's sums of the first four powers of the deviations from the mean of all: one
    pass over ``a`` instead of one a group. The same as ``kurtosis(a[group != g])`` to
    round-off: the mean of what is left moves by far less than a standard deviation."""
    samples = _as_series(a, "a")
    deviations = samples - samples.mean()
    square = deviations * deviations
    sums = np.stack([np.bincount(group, weights, n_groups)
                     for weights in (None, deviations, square, square * deviations,
                                     square * square)])
    count, s1, s2, s3, s4 = sums.sum(axis=1, keepdims=True) - sums
    if not np.all(count > 0):
        raise ValueError("a group holds every sample; the kurtosis without it is undefined")
    shift = s1 / count  # the mean of the rest about the mean of all
    second_moment = s2 / count - shift * shift
    if not np.all(second_moment > 0):
        raise ValueError("a has zero variance without one of its groups; its kurtosis is "
                         "undefined")
    fourth_moment = (s4 - 4.0 * shift * s3 + 6.0 * shift * shift * s2) / count - 3.0 * shift ** 4
    return fourth_moment / (second_moment * second_moment)


def kurtosis_factors(a: np.ndarray) -> tuple[float, float]:
    """The kurtosis of samples pooled over sample times, split into a factor within a
    time and one across times: <a^4> / <a^2>^2 = K_within * K_across, with
    K_within = <m4> / <m2^2> and K_across = <m2^2> / <m2>^2, where m2 and m4 are the
    second and fourth moments of the particles at one time and <.> averages over times.

    ``a`` is (times, particles), each row with zero mean (the pair forces sum to zero, so
    the accelerations of all particles at one time do). K_across is 1 for a steady
    variance and grows when the variance changes in time (a transient, or
    intermittency): a mixture of Gaussians of different widths has kurtosis above 3
    although each is Gaussian (K_within = 3).
    """
    samples = np.asarray(a, dtype=float)
    if samples.ndim != 2 or samples.shape[0] < 1 or samples.shape[1] < 2:
        raise ValueError(f"a must be (times, particles) with at least 2 particles, got {samples.shape}")
    m2 = np.mean(samples**2, axis=1)
    m4 = np.mean(samples**4, axis=1)
    if not np.all(m2 > 0):
        raise ValueError("a has a time with zero variance; its kurtosis is undefined")
    return float(m4.mean() / np.mean(m2**2)), float(np.mean(m2**2) / m2.mean() ** 2)


def radial_distribution(pair_counts: np.ndarray, r_max: float, n_particles: int,
                        volume: float, dimension: int = 2) -> tuple[np.ndarray, np.ndarray]:
    """g(r) in equal bins over [0, r_max] from the pair counts of each sample (rows: times,
    columns: bins; each pair counted once), with a standard error from up to 10
    contiguous blocks of samples.

    g = mean count / ideal count, the ideal count of a bin being the pairs an uncorrelated
    fluid of the same density puts there: N (N - 1) / 2 * shell measure / box ``volume``
    (the ring's area in 2D, the spherical shell's volume in 3D).
    """
    counts = np.asarray(pair_counts, dtype=float)
    if counts.ndim != 2 or counts.shape[0] < 1:
        raise ValueError(f"pair_counts must be (samples, bins), got shape {counts.shape}")
    edges = np.linspace(0.0, r_max, counts.shape[1] + 1)
    if dimension == 2:
        shells = np.pi * np.diff(edges**2)
    else:
        shells = 4.0 / 3.0 * np.pi * np.diff(edges**3)
    ideal = 0.5 * n_particles * (n_particles - 1) * shells / volume
    n_blocks = min(10, counts.shape[0])
    if n_blocks < 2:
        return counts.mean(axis=0) / ideal, np.full(counts.shape[1], np.nan)
    blocks = np.array([b.mean(axis=0) for b in np.array_split(counts, n_blocks)]) / ideal
    return counts.mean(axis=0) / ideal, blocks.std(axis=0, ddof=1) / math.sqrt(n_blocks)


def scaled_pdf(
    a: np.ndarray, bins: int = 81, span: float = 10.0
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Histogram density of the samples scaled to zero mean and unit variance.

    z = (a - mean) / std is binned into ``bins`` equal bins over [-span, span];
    pdf = count / (n * width), normalised by the total sample count so that it
    integrates to the fraction of samples inside the span.  The Poisson error
    is sqrt(count) / (n * width); empty bins have pdf 0 and error 0.  This is
    the representation of Fig. 2 of Ellero et al. (2010).

    Returns (bin centres, pdf, pdf standard error).
    """
    samples = _as_series(a, "a")
    if bins < 1:
        raise ValueError(f"bins must be at least 1, got {bins}")
    if not np.isfinite(span) or span <= 0:
        raise ValueError(f"span must be positive and finite, got {span}")
    spread = samples.std()
    if spread == 0:
        raise ValueError("a has zero variance; it cannot be scaled to unit variance")
    scaled = (samples - samples.mean()) / spread
    counts, edges = np.histogram(scaled, bins=bins, range=(-span, span))
    normalisation = samples.size * np.diff(edges)
    centers = 0.5 * (edges[:-1] + edges[1:])
    return centers, counts / normalisation, np.sqrt(counts) / normalisation


def _check_stretched_parameters(beta: float, g: float, sigma: float) -> None:
    """Raise ValueError unless the stretched exponential is normalisable."""
    if not np.isfinite(beta) or beta < 0:
        raise ValueError(f"beta must be finite and non-negative, got {beta}")
    if not 0 <= g < 2:
        raise ValueError(f"g must be in [0, 2) for a normalisable density, got {g}")
    if not np.isfinite(sigma) or sigma <= 0:
        raise ValueError(f"sigma must be positive and finite, got {sigma}")


def _stretched_exponent(u: np.ndarray, beta: float, g: float) -> np.ndarray:
    """Exponent -u^2 / (1 + |u beta|^g) of the stretched exponential, u = a / sigma."""
    return -(u**2) / (1.0 + np.abs(u * beta) ** g)


def _stretched_normalisation(beta: float, g: float, sigma: float) -> float:
    """Integral over the real line of exp(-a^2 / ((1 + |a beta / sigma|^g) sigma^2)).

    Integrates the even integrand over u = a / sigma >= 0 decade by decade, so
    heavy tails (g near 2) are resolved, until the integrand times u falls
    below 1e-16 of the accumulated integral.
    """

    def integrand(u: float) -> float:
        return float(np.exp(_stretched_exponent(u, beta, g)))

    half_integral = quad(integrand, 0.0, 1.0)[0]
    lower = 1.0
    while True:
        upper = 10.0 * lower
        half_integral += quad(integrand, lower, upper, limit=200)[0]
        if integrand(upper) * upper <= 1e-16 * half_integral:
            return 2.0 * sigma * half_integral
        if upper >= 1e300:
            raise ValueError(
                f"stretched exponential with beta={beta}, g={g} is too heavy-tailed "
                "to normalise in floating point"
            )
        lower = upper


def _log_stretched_exponential(
    a: np.ndarray, beta: float, g: float, sigma: float = 1.0
) -> np.ndarray:
    """Natural log of :func:`stretched_exponential` (no underflow in the tails)."""
    _check_stretched_parameters(beta, g, sigma)
    exponent = _stretched_exponent(np.asarray(a, dtype=float) / sigma, beta, g)
    return exponent - np.log(_stretched_normalisation(beta, g, sigma))


def stretched_exponential(a: np.ndarray, beta: float, g: float, sigma: float = 1.0) -> np.ndarray:
    """Normalised stretched exponential P(a) ~ exp(-a^2 / ((1 + |a beta / sigma|^g) sigma^2)).

    This is the form Ellero, Espanol & Adams, Phys. Rev. E 82, 046702 (2010)
    take from La Porta et al., Nature 409, 1017 (2001) for the acceleration PDF;
    with sigma = 1, beta = 0.63, g = 1.56 it is the curve of their Fig. 2.  Near
    a = 0 it is Gaussian with width sigma; for large |a| it decays as
    exp(-|a|^(2-g) / (beta^g sigma^(2-g))), so it is normalisable only for g < 2.
    sigma is a core width, not the standard deviation: the paper's curve has
    variance of about 8.7.  The normalisation (integral 1 over the real line) is
    computed numerically with scipy.integrate.quad once per call.
    """
    return np.exp(_log_stretched_exponential(a, beta, g, sigma))


def stretched_moments(beta: float, g: float, sigma: float = 1.0, tail=(5.0, 10.0)) -> tuple[float, float]:
    """(variance, mass of tail[0] <= |a| < tail[1]) of :func:`stretched_exponential`.

    The paper's curve (sigma = 1, beta = 0.63, g = 1.56) has a variance of about 8.7:
    it is not a unit-variance curve, so to compare its shape with a PDF of a / std(a)
    it must be drawn with sigma = 1 / sqrt(8.7)."""
    norm = _stretched_normalisation(beta, g, sigma)

    def density(a):
        return float(np.exp(_stretched_exponent(np.array(a / sigma), beta, g))) / norm
    second = 2.0 * quad(lambda a: a * a * density(a), 0.0, np.inf, limit=200)[0]
    mass = 2.0 * quad(density, tail[0], tail[1], limit=200)[0]
    return second, mass


def tail_mass(centers: np.ndarray, pdf: np.ndarray, tail=(5.0, 10.0)) -> float:
    """Probability of tail[0] <= |a| < tail[1] in a histogram of equal bins (pdf per unit a)."""
    centers = _as_series(centers, "centers")
    width = centers[1] - centers[0]
    inside = (np.abs(centers) >= tail[0]) & (np.abs(centers) < tail[1])
    return float(np.sum(_as_series(pdf, "pdf")[inside]) * width)


@dataclass(frozen=True)
class StretchedFit:
    """sigma, beta and g of :func:`stretched_exponential` fitted to a histogram, with their
    one-standard-deviation errors."""

    sigma: float
    sigma_err: float
    beta: float
    beta_err: float
    g: float
    g_err: float


def fit_stretched_exponential(centers: np.ndarray, pdf: np.ndarray,
                              pdf_stderr: np.ndarray) -> StretchedFit:
    """Fit sigma, beta and g of :func:`stretched_exponential` to a histogram.

    sigma is fitted too: a histogram of a / std(a) has unit variance, which the
    paper's curve (sigma = 1) has not, so fixing sigma = 1 would bend beta and g to
    make up for the width. The fit is weighted least squares on log(pdf) over
    non-empty bins, with the error of log(pdf) taken as pdf_stderr / pdf and treated
    as absolute (Poisson errors are known, not rescaled by chi^2). It starts from
    sigma = 1 and the paper's beta and g. Bounds: 0.05 <= sigma <= 5,
    0 <= beta <= 10 and 0 <= g <= 1.9 (g must stay below 2 for the density to be
    normalisable). beta is poorly determined when g is small (the tail then hardly
    depends on it): compare tails through g, or :func:`tail_mass`.
    """
    centers = _as_series(centers, "centers")
    pdf = _as_series(pdf, "pdf")
    pdf_stderr = _as_series(pdf_stderr, "pdf_stderr")
    if not centers.shape == pdf.shape == pdf_stderr.shape:
        raise ValueError(
            f"centers, pdf and pdf_stderr must have the same shape, got "
            f"{centers.shape}, {pdf.shape}, {pdf_stderr.shape}"
        )
    if np.any(pdf < 0) or np.any(pdf_stderr < 0):
        raise ValueError("pdf and pdf_stderr must be non-negative")
    filled = (pdf > 0) & (pdf_stderr > 0)
    if np.count_nonzero(filled) < 4:
        raise ValueError("pdf needs at least 4 non-empty bins to fit three parameters")

    def log_model(a: np.ndarray, sigma: float, beta: float, g: float) -> np.ndarray:
        return _log_stretched_exponential(a, beta, g, sigma)

    parameters, covariance = curve_fit(
        log_model,
        centers[filled],
        np.log(pdf[filled]),
        p0=(1.0, PAPER_BETA, PAPER_G),
        sigma=pdf_stderr[filled] / pdf[filled],
        absolute_sigma=True,
        bounds=([_FIT_SIGMA_MIN, 0.0, 0.0], [_FIT_SIGMA_MAX, _FIT_BETA_MAX, _FIT_G_MAX]),
    )
    errors = np.sqrt(np.diag(covariance))
    return StretchedFit(*(float(v) for pair in zip(parameters, errors) for v in pair))


@dataclass(frozen=True)
class DecayFit:
    """Exponential decay a(t) = a0 exp(-rate t) fitted to a wave amplitude.

    ``valid`` is False when the amplitude oscillates (changes sign while above
    the noise) or is not exponential; ``reason`` says which. ``t_end`` is the
    end of the fitted window.
    """

    rate: float
    rate_stderr: float
    valid: bool
    oscillating: bool
    t_end: float
    reason: str


def fit_decay(t: np.ndarray, a: np.ndarray, noise: float) -> DecayFit:
    """Fit log a(t) by a straight line from t = 0 until a first falls below
    max(a0 / 10, 3 noise); ``noise`` is the amplitude's noise level (e.g. the
    rms of the out-of-phase projection). Flags a sign change above the noise
    as oscillating and an R^2 below 0.99 of the log-linear fit as not exponential.
    """
    t = _as_series(t, "t")
    a = _as_series(a, "a")
    if t.shape != a.shape:
        raise ValueError(f"t and a must have the same shape, got {t.shape} and {a.shape}")
    a0 = a[0]
    if a0 <= 0:
        raise ValueError(f"a[0] = {a0!r} must be > 0 (the initial amplitude)")
    floor = max(0.1 * a0, 3.0 * abs(noise))
    below = np.flatnonzero(a < floor)
    end = int(below[0]) if below.size else a.size
    oscillating = bool(np.any(a[end:] < -3.0 * abs(noise)) and end < a.size)
    window = slice(0, max(end, 2))
    if end < 5:
        return DecayFit(math.nan, math.nan, False, oscillating, float(t[end - 1] if end else t[0]),
                        "decays below the noise within 5 samples")
    tt, la = t[window], np.log(a[window])
    slope, intercept = np.polyfit(tt, la, 1)
    resid = la - (slope * tt + intercept)
    r2 = 1.0 - resid.var() / la.var() if la.var() > 0 else 0.0
    stderr = math.sqrt(resid.var() * tt.size / (tt.size - 2) / np.sum((tt - tt.mean()) ** 2))
    reason = "oscillates (elastic response)" if oscillating else (
        "not exponential (R^2 < 0.99)" if r2 < 0.99 else "")
    return DecayFit(float(-slope), float(stderr), not reason, oscillating, float(tt[-1]), reason)


@dataclass(frozen=True)
class VelocityProfile:
    """Time-mean deviation of <v_x>(y) from the imposed shear profile.

    ``mean`` and ``stderr`` are per slab; ``rms`` is the rms over slabs of
    ``mean`` and ``rms_noise`` the rms of ``stderr``, the level that noise alone
    gives; all four in units of the half velocity difference V0 = shear_rate L / 2.
    ``shear_ratio`` is the slope of the measured profile over the imposed shear
    rate (1 for a perfect flow), a :class:`BlockAverage` of the per-record slopes.
    """

    mean: np.ndarray
    stderr: np.ndarray
    shear_ratio: BlockAverage
    rms: float
    rms_noise: float


def velocity_profile(deviation: np.ndarray, y: np.ndarray, shear_rate: float,
                     box_length: float) -> VelocityProfile:
    """Analyse records (rows) of the mean c_x = v_x - shear_rate (y - L/2) in slabs
    centred at ``y``: the slope of each record's profile by least squares, and the
    per-slab means, all with blocking errors over the records."""
    deviation = np.asarray(deviation, dtype=float)
    y = _as_series(y, "y")
    if deviation.ndim != 2 or deviation.shape[1] != y.size or deviation.shape[0] == 0:
        raise ValueError(f"deviation must have shape (records, {y.size}), got {deviation.shape}")
    slabs = [block_average(column) for column in deviation.T]
    centred = y - y.mean()
    slopes = deviation @ centred / np.sum(centred**2)
    v0 = 0.5 * shear_rate * box_length
    mean = np.array([s.mean for s in slabs]) / v0
    stderr = np.array([s.stderr for s in slabs]) / v0
    return VelocityProfile(mean=mean, stderr=stderr,
                           shear_ratio=block_average(1.0 + slopes / shear_rate),
                           rms=float(np.sqrt(np.mean(mean**2))),
                           rms_noise=float(np.sqrt(np.mean(stderr**2))))
