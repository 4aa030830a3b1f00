"""The paper's figures from a campaign summary (matplotlib, Agg backend).

fig1: Fig. 1 of Ellero, Espanol & Adams (2010): top, |eta_x| / eta0 against
      eta0 for the kinetic, potential, dissipative and total viscosities and
      the energy-balance one, one panel per Mach number (open markers: the
      mean is negative); bottom, <rho> against eta0.
fig2: Fig. 2: PDF of a_x / sigma at one Mach number for several eta0, with
      the unit Gaussian, the paper's stretched exponential (beta 0.63, g 1.56) as
      published and at unit variance, our fit of it (sigma, beta, g) to the smallest
      eta0, and the mass between 5 and 10 standard deviations of each.
fig3: Fig. 3: kurtosis of a_x against 1 / eta0, per Mach number; Gaussian 3; and its
      factor within a sample time (dotted), which a variance changing in time leaves at 3.
fig4: Fig. 4: one snapshot per run (rows) of the peculiar velocity, the
      acceleration and the density (columns), particles coloured by value.
fig_profile: the deviation of the mean velocity profile <v_x>(y) from the
      imposed shear_rate (y - L/2), per Mach number, and its rms against eta0.
fig_rdf: g(r) against r / dx, per Mach number, one line per eta0.
fig_study: a study beyond the main grid, eta_pot / eta0 (and eta_diss, eta_kin)
      against kappa (fig_kappa), against N (fig_size) or across SPH schemes (fig_schemes).
fig_wave: the shear-wave viscosity against eta0 beside the stress's.
Points not shown equivalent at dt/2 (the time-step check) are circled in red, points whose kept
window drifts are boxed in orange, both listed under the plot; points whose run blew up (``failed`` in the summary) are not drawn
and are listed under the plot in grey, with a grey line at their eta0.
"""

from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.backend_bases import FigureCanvasBase  # noqa: E402
import numpy as np  # noqa: E402
import xarray as xr  # noqa: E402

from ..analysis import statistics as analysis  # noqa: E402
from ..data.netcdf import atomic  # noqa: E402

MARKERS = {"eta_kin": ("o", "C0", r"$\eta_{\rm kin}$"), "eta_pot": ("s", "C1", r"$\eta_{\rm pot}$"),
           "eta_diss": ("^", "C2", r"$\eta_{\rm diss}$"), "eta_total": ("D", "k", r"$\eta$"),
           "eta_energy": ("x", "C3", r"$\eta_{\rm energy}$")}


def _title(fig, title: str, quick_look: bool) -> None:
    text = title + ("\n[QUICK LOOK: short runs, not the paper's statistics]" if quick_look else "")
    # parse_math=False: a title is the user's text, never mathtext ("$x^$" must not fail)
    fig.suptitle(text, fontsize=9, color="C3" if quick_look else "k", parse_math=False)


def _against_eta0(ax, ylabel: str, legend_size: float) -> None:
    """Log-log axes of a quantity against eta0, with a legend."""
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel(r"$\eta_0$")
    ax.set_ylabel(ylabel)
    ax.legend(fontsize=legend_size)


def _flagged(summary: xr.Dataset, mach: float, name: str, bad: int) -> list[float]:
    """eta0 of the points at ``mach`` whose flag ``name`` is ``bad``."""
    if name not in summary:
        return []
    flag = summary[name].sel(mach=mach)
    return [float(e) for e, v in zip(flag["eta0"].values, flag.values) if v == bad]


#: points marked around their value: flag, bad value, marker, colour, footnote
MARKED = (("timestep_ok", 0, "o", "C3", "red circles: not shown equivalent at dt/2"),
          ("stationary", 0, "s", "C1", "orange squares: the kept window drifts"))


def _mark(ax, summary: xr.Dataset, mach: float, y, inverse: bool = False) -> None:
    """Mark the flagged points at ``mach``; ``y(eta0)`` is where the point is drawn."""
    for name, bad, marker, colour, _ in MARKED:
        for e in _flagged(summary, mach, name, bad):
            ax.plot([1 / e if inverse else e], [y(e)], marker, ms=13, mfc="none", mec=colour,
                    mew=1.5)




def _usable(summary: xr.Dataset) -> xr.Dataset:
    """The summary with every value of a blown-up point set to NaN (not drawn)."""
    if "failed" not in summary:
        return summary
    keep = summary["failed"] == 0
    return xr.Dataset({name: (var.where(keep) if var.dtype.kind == "f" and "mach" in var.dims
                              and "eta0" in var.dims else var)
                       for name, var in summary.data_vars.items()}, attrs=summary.attrs)


def _mark_blown_up(ax, summary: xr.Dataset, mach: float, inverse: bool = False) -> None:
    for e in _flagged(summary, mach, "failed", 1):
        ax.axvline(1 / e if inverse else e, color="0.6", lw=1, ls=":")


def _footnote(fig, summary: xr.Dataset) -> None:
    notes = [(name, bad, what, colour) for name, bad, _, colour, what in MARKED]
    notes.append(("failed", 1, "not drawn (grey lines): the run blew up", "0.4"))
    for k, (name, bad_value, what, colour) in enumerate(notes):
        height = 0.005 + 0.015 * k
        parts = []
        for mach in summary["mach"].values:
            bad = _flagged(summary, mach, name, bad_value)
            if bad:
                parts.append(f"Ma={mach:g}: eta0 = " + ", ".join(f"{e:g}" for e in bad))
        if parts:
            fig.text(0.01, height, f"{what} (" + "; ".join(parts) + ")", fontsize=7,
                     color=colour, va="bottom")


def fig1(summary: xr.Dataset, title: str = "", quick_look: bool = False):
    """|eta_x|/eta0 against eta0 (top) and <rho> against eta0 (bottom), per Mach number."""
    marks, summary = summary, _usable(summary)
    machs = summary["mach"].values
    fig, axes = plt.subplots(2, len(machs), figsize=(5 * len(machs), 7.5), squeeze=False,
                             sharex=True, gridspec_kw={"height_ratios": [2, 1]})
    eta0 = summary["eta0"].values
    for j, mach in enumerate(machs):
        top, bottom = axes[0, j], axes[1, j]
        point = summary.sel(mach=mach)
        for name, (marker, color, label) in MARKERS.items():
            ratio = point[name].values / eta0
            err = point[f"{name}_stderr"].values / eta0
            size = np.abs(ratio)
            top.errorbar(eta0, size, yerr=np.minimum(err, 0.999 * size), fmt="none",
                         ecolor=color, elinewidth=0.8, capsize=2)
            positive = ratio >= 0
            top.plot(eta0[positive], size[positive], marker, color=color, ls="-", lw=0.6,
                     label=label, mfc=color if marker != "x" else None)
            if (~positive).any():
                top.plot(eta0[~positive], size[~positive], marker, color=color, mfc="none",
                         ls="none")
        top.axhline(1.0, color="0.5", lw=0.8, ls="--")
        for ax in (top, bottom):
            _mark_blown_up(ax, marks, mach)
        _mark(top, summary, mach, lambda e: abs(float(point["eta_total"].sel(eta0=e))) / e)
        top.set_xscale("log")
        top.set_yscale("log")
        top.set_title(f"Ma = {mach:g}")
        top.set_ylabel(r"$|\eta_x| / \eta_0$")
        if j == 0:
            top.legend(fontsize=8, title="open: negative", title_fontsize=7)
        bottom.errorbar(eta0, point["rho_mean"].values, yerr=point["rho_mean_stderr"].values,
                        fmt="o-", color="k", ms=4, capsize=2)
        bottom.set_xlabel(r"$\eta_0$")
        bottom.set_ylabel(r"$\langle\rho\rangle$")
    _title(fig, title, quick_look)
    _footnote(fig, marks)
    fig.tight_layout(rect=(0, 0.05, 1, 0.96))
    return fig


def fig2(summary: xr.Dataset, mach: float, eta0_values, title: str = "", quick_look: bool = False):
    """PDFs of a_x / sigma at ``mach`` for ``eta0_values``; Gaussian, paper's form, our fit."""
    fig, ax = plt.subplots(figsize=(6, 4.5))
    marks, summary = summary, _usable(summary)
    point = summary.sel(mach=mach, method="nearest")
    centers = summary["a_bin"].values
    chosen = sorted(float(point["eta0"].sel(eta0=e, method="nearest")) for e in eta0_values)
    for k, e in enumerate(chosen):
        pdf = point["accel_pdf"].sel(eta0=e).values
        err = point["accel_pdf_stderr"].sel(eta0=e).values
        shown = pdf > 0
        tail = (f"tail {analysis.tail_mass(centers, pdf):.1e}" if np.all(np.isfinite(pdf))
                else "no PDF")  # a point not drawn (failed) has none
        ax.errorbar(centers[shown], pdf[shown], yerr=np.minimum(err[shown], 0.999 * pdf[shown]),
                    fmt="o", ms=3, color=f"C{k}", capsize=1.5, label=rf"$\eta_0$ = {e:g}; {tail}")
    a = np.linspace(centers[0], centers[-1], 400)
    ax.plot(a, np.exp(-a**2 / 2) / np.sqrt(2 * np.pi), "k:", label=r"Gaussian, $\sigma = 1$")
    paper = (analysis.PAPER_BETA, analysis.PAPER_G)
    variance, _ = analysis.stretched_moments(*paper)
    unit = 1.0 / np.sqrt(variance)  # the paper's shape at unit variance
    _, paper_tail = analysis.stretched_moments(*paper, sigma=unit)
    ax.plot(a, analysis.stretched_exponential(a, *paper), "b-", lw=1,
            label=rf"paper: $\sigma$ = 1, $\beta$ = {paper[0]}, $g$ = {paper[1]} "
                  rf"(variance {variance:.1f})")
    ax.plot(a, analysis.stretched_exponential(a, *paper, sigma=unit), "b--", lw=1,
            label=rf"paper's $\beta$, $g$ at unit variance ($\sigma$ = {unit:.2f}); "
                  f"tail {paper_tail:.1e}")
    smallest = chosen[0]
    try:
        fit = analysis.fit_stretched_exponential(
            centers, point["accel_pdf"].sel(eta0=smallest).values,
            point["accel_pdf_stderr"].sel(eta0=smallest).values)
        ax.plot(a, analysis.stretched_exponential(a, fit.beta, fit.g, fit.sigma), "C3--", lw=1,
                label=rf"fit $\eta_0$ = {smallest:g}: $\sigma$ = {fit.sigma:.2f}, "
                      rf"$\beta$ = {fit.beta:.2f}$\pm${fit.beta_err:.2f}, "
                      rf"$g$ = {fit.g:.2f}$\pm${fit.g_err:.2f}")
    except (ValueError, RuntimeError) as err:  # too few or degenerate samples: say so
        ax.text(0.02, 0.02, f"no fit: {err}", transform=ax.transAxes, fontsize=7, color="C3")
    ax.text(0.98, 0.98, "tail: probability of 5 < |a| < 10", transform=ax.transAxes,
            fontsize=7, ha="right", va="top")
    ax.set_yscale("log")
    ax.set_ylim(bottom=1e-6)
    ax.set_xlabel(r"$a_x / \sigma_{a_x}$")
    ax.set_ylabel(r"$P(a_x / \sigma_{a_x})$")
    ax.set_title(f"Ma = {float(point['mach']):g}", fontsize=10)
    ax.legend(fontsize=6, loc="lower center")
    _title(fig, title, quick_look)
    _footnote(fig, marks)
    fig.tight_layout(rect=(0, 0.05, 1, 0.95))
    return fig


def fig3(summary: xr.Dataset, title: str = "", quick_look: bool = False):
    """Kurtosis of a_x against 1 / eta0 per Mach number, Gaussian value 3 marked."""
    fig, ax = plt.subplots(figsize=(6, 4.5))
    marks, summary = summary, _usable(summary)
    for k, mach in enumerate(summary["mach"].values):
        _mark_blown_up(ax, marks, mach, inverse=True)
        point = summary.sel(mach=mach)
        inverse = 1.0 / point["eta0"].values
        ax.errorbar(inverse, point["accel_kurtosis"].values,
                    yerr=point["accel_kurtosis_stderr"].values, fmt="o-", ms=4, capsize=2,
                    color=f"C{k}", label=f"Ma = {mach:g}")
        _mark(ax, summary, mach, lambda e: float(point["accel_kurtosis"].sel(eta0=e)), inverse=True)
        if "accel_kurtosis_within" in point:
            ax.plot(inverse, point["accel_kurtosis_within"].values, ":", marker=".", ms=4,
                    color=f"C{k}", label=f"within a sample time, Ma = {mach:g}")
    ax.axhline(3.0, color="0.4", ls="--", lw=0.8, label="Gaussian (3)")
    ax.set_xscale("log")
    ax.set_xlabel(r"$1 / \eta_0$")
    ax.set_ylabel(r"kurtosis $\langle a_x^4\rangle / \langle a_x^2\rangle^2$")
    ax.legend(fontsize=8)
    _title(fig, title, quick_look)
    _footnote(fig, marks)
    fig.tight_layout(rect=(0, 0.06, 1, 0.95))
    return fig


def fig4(series_list, title: str = "", quick_look: bool = False):
    """Last snapshot of each series (rows): peculiar velocity, acceleration, density."""
    fig, axes = plt.subplots(len(series_list), 3, figsize=(12, 3.8 * len(series_list)),
                             squeeze=False)
    for row, series in zip(axes, series_list):
        if "snapshot_x" not in series and series.attrs.get("status") == "failed":
            row[1].text(0.5, 0.5, f"Ma = {float(series.attrs['mach']):g}, eta0 = "
                        f"{float(series.attrs['eta0']):g}: the run blew up before its first "
                        "snapshot", ha="center", va="center", fontsize=8, wrap=True)
            for ax in row:
                ax.set_axis_off()
            continue
        if "snapshot_x" not in series:
            raise ValueError(f"series of eta0 = {series.attrs.get('eta0')} has no snapshots")
        last = {k: series[f"snapshot_{k}"].values[-1] for k in ("x", "y", "cx", "cy", "ax", "ay", "rho")}
        when = float(series["snapshot_time"].values[-1])
        label = f"Ma = {float(series.attrs['mach']):g}, $\\eta_0$ = {float(series.attrs['eta0']):g}, t = {when:.3g}"
        speed = np.hypot(last["cx"], last["cy"])
        accel = np.hypot(last["ax"], last["ay"])
        panels = ((speed, r"$|\mathbf{c}|$ (peculiar velocity)", "viridis"),
                  (accel, r"$|\mathbf{a}|$", "magma"), (last["rho"], r"$\rho$", "coolwarm"))
        for ax, (value, name, cmap) in zip(row, panels):
            dots = ax.scatter(last["x"], last["y"], c=value, s=6, cmap=cmap)
            fig.colorbar(dots, ax=ax, label=name)
            ax.set_aspect("equal")
            ax.set_xlabel("$x$")
            ax.set_ylabel("$y$")
            ax.set_title(label, fontsize=8)
        row[0].quiver(last["x"], last["y"], last["cx"], last["cy"], color="k", alpha=0.5,
                      width=0.002)
    _title(fig, title, quick_look)
    fig.tight_layout(rect=(0, 0, 1, 0.96))
    return fig


def fig_wave(waves: xr.Dataset, summary: xr.Dataset, title: str = "", quick_look: bool = False):
    """eta_eff / eta0 from the shear-wave decay against eta0, beside the stress's eta / eta0.

    Filled markers: valid decay fits; open red markers: the amplitude rang or did not
    decay exponentially (the fit is shown but not to be trusted).
    """
    fig, ax = plt.subplots(figsize=(6, 4.5))
    for k, mach in enumerate(waves["mach"].values):
        w = waves.sel(mach=mach)
        eta0 = w["eta0"].values
        ratio, err = w["eta_eff"].values / eta0, w["eta_eff_stderr"].values / eta0
        valid = w["fit_valid"].values.astype(bool)
        ax.errorbar(eta0[valid], ratio[valid], yerr=err[valid], fmt="o", color=f"C{k}",
                    capsize=2, label=f"shear wave, Ma = {mach:g}")
        ax.plot(eta0[~valid], ratio[~valid], "o", mfc="none", mec="C3", ms=8,
                label="wave fit invalid (rings or not exponential)" if (~valid).any() else None)
        if mach in summary["mach"].values:
            s = _usable(summary).sel(mach=mach)
            ax.plot(s["eta0"].values, s["eta_total"].values / s["eta0"].values, "D-", ms=3,
                    lw=0.8, color=f"C{k}", alpha=0.6, label=f"stress $\\eta/\\eta_0$, Ma = {mach:g}")
    ax.axhline(1.0, color="0.5", ls="--", lw=0.8)
    _against_eta0(ax, r"$\eta_{\rm eff} / \eta_0$", legend_size=7)
    _title(fig, title, quick_look)
    fig.tight_layout(rect=(0, 0, 1, 0.95))
    return fig


def fig_profile(summary: xr.Dataset, title: str = "", quick_look: bool = False):
    """Mean velocity profile under shear: the deviation <v_x>(y) - shear_rate (y - L/2)
    per slab (one panel per Mach number, one line per eta0), and its rms against eta0
    beside the rms that noise alone gives."""
    marks, summary = summary, _usable(summary)
    machs = summary["mach"].values
    fig, axes = plt.subplots(1, len(machs) + 1, figsize=(4.2 * (len(machs) + 1), 4))
    y = summary["y_slab"].values
    colours = plt.cm.viridis(np.linspace(0, 0.9, summary.sizes["eta0"]))
    for ax, mach in zip(axes, machs):
        for colour, eta0 in zip(colours, summary["eta0"].values):
            point = summary.sel(mach=mach, eta0=eta0)
            ax.errorbar(y, point["profile_deviation"].values,
                        yerr=point["profile_deviation_stderr"].values, fmt=".-", ms=3, lw=0.8,
                        capsize=1.5, color=colour, label=f"$\\eta_0$ = {eta0:g}")
        ax.axhline(0.0, color="0.5", lw=0.8)
        ax.set_xlabel("$y / L$")
        ax.set_ylabel(r"$(\langle v_x\rangle - \dot\gamma (y - L/2)) / V_0$")
        ax.set_title(f"Ma = {mach:g}", fontsize=9)
    axes[0].legend(fontsize=6, ncol=2)
    ax = axes[-1]
    for k, mach in enumerate(machs):
        point = summary.sel(mach=mach)
        ax.plot(point["eta0"], point["profile_rms_deviation"], "o-", ms=4, color=f"C{k}",
                label=f"rms deviation, Ma = {mach:g}")
        ax.plot(point["eta0"], point["profile_rms_noise"], ":", color=f"C{k}",
                label=f"noise level, Ma = {mach:g}")
    for mach in machs:
        _mark_blown_up(ax, marks, mach)
    _against_eta0(ax, r"rms deviation / $V_0$", legend_size=6)
    _title(fig, title, quick_look)
    _footnote(fig, marks)
    fig.tight_layout(rect=(0, 0.07, 1, 0.92))
    return fig


def fig_rdf(summary: xr.Dataset, title: str = "", quick_look: bool = False):
    """g(r) after the sample cut against r / dx, one panel per Mach number, one line per
    eta0: pairing or clustering shows as weight well inside the lattice spacing dx, order
    as sharp shells (a square lattice has them at 1, sqrt 2, 2, ...)."""
    marks, summary = summary, _usable(summary)
    machs = summary["mach"].values
    fig, axes = plt.subplots(1, len(machs), figsize=(5 * len(machs), 4), squeeze=False)
    r = summary["r_bin"].values
    colours = plt.cm.viridis(np.linspace(0, 0.9, summary.sizes["eta0"]))
    for ax, mach in zip(axes[0], machs):
        for colour, eta0 in zip(colours, summary["eta0"].values):
            point = summary.sel(mach=mach, eta0=eta0)
            ax.errorbar(r, point["rdf"].values, yerr=point["rdf_stderr"].values, fmt=".-",
                        ms=3, lw=0.8, capsize=1, color=colour, label=f"$\\eta_0$ = {eta0:g}")
        for shell in (1.0, np.sqrt(2.0), 2.0):
            ax.axvline(shell, color="0.7", lw=0.6, ls=":")
        ax.axhline(1.0, color="0.5", lw=0.8)
        ax.set_xlabel(r"$r / \Delta x$")
        ax.set_ylabel("$g(r)$")
        ax.set_title(f"Ma = {mach:g}", fontsize=9)
    axes[0, 0].legend(fontsize=6, ncol=2)
    _title(fig, title, quick_look)
    _footnote(fig, marks)
    fig.tight_layout(rect=(0, 0.07, 1, 0.92))
    return fig


#: the axis of a study's figure: its dimension -> (label, positions of its values)
STUDY_AXES = {"kappa": (r"$\kappa = h / \Delta x$", lambda v: v),
              "n_side": (r"$N = n_{\rm side}^2$", lambda v: v.astype(float) ** 2),
              "scheme": ("SPH scheme (kernel/viscous force)",
                         lambda v: np.arange(len(v), dtype=float))}


def fig_study(study: xr.Dataset, over: str, title: str = "", quick_look: bool = False):
    """A study over ``over`` (kappa, n_side or scheme): eta_pot / eta0 (and eta_diss,
    eta_kin) against kappa = h / dx, against N or across SPH schemes, one series per
    (Mach, eta0); the paper: eta_pot tends to zero as kappa grows, eta_kin and eta_diss
    depend only weakly on either. Across schemes the markers are not joined (the axis is
    not ordered) and each series is shifted a little so that the error bars do not hide
    each other. Runs whose blocking found no plateau are circled in red (their errors are
    lower bounds)."""
    categorical = over == "scheme"
    fig, axes = plt.subplots(1, 2, figsize=(10, 6.5 if categorical else 4.2))
    x_label, axis = STUDY_AXES[over]
    x = axis(study[over].values)
    line, dotted = ("", "") if categorical else ("-", ":")
    series = [(mach, eta0) for mach in study["mach"].values for eta0 in study["eta0"].values
              if np.isfinite(study["eta_pot"].sel(mach=mach, eta0=eta0).values).any()]
    k, flagged = 0, False
    for mach, eta0 in series:
        point = study.sel(mach=mach, eta0=eta0)
        at = x + 0.3 * (k / (len(series) - 1) - 0.5) if categorical and len(series) > 1 else x
        label = f"Ma = {mach:g}, $\\eta_0$ = {eta0:g}"
        axes[0].errorbar(at, point["eta_pot"] / eta0, yerr=point["eta_pot_stderr"] / eta0,
                         fmt="s" + line, ms=4, capsize=2, color=f"C{k}", label=label)
        short = point["eta_total_plateau"].values == 0
        axes[0].plot(at[short], (point["eta_pot"] / eta0).values[short], "o", ms=11,
                     mfc="none", mec="C3", mew=1.5,
                     label=None if flagged or not short.any() else
                     "no blocking plateau (run too short, error a lower bound)")
        flagged = flagged or bool(short.any())
        for name, fmt in (("eta_diss", "^" + line), ("eta_kin", "o" + dotted)):
            axes[1].errorbar(at, point[name] / eta0, yerr=point[f"{name}_stderr"] / eta0,
                             fmt=fmt, ms=4, capsize=2, color=f"C{k}",
                             label=f"{MARKERS[name][2]}, {label}")
        k += 1
    axes[0].axhline(0.0, color="0.5", lw=0.8)
    axes[0].set_ylabel(r"$\eta_{\rm pot} / \eta_0$")
    axes[1].axhline(1.0, color="0.5", ls="--", lw=0.8)
    axes[1].set_ylabel(r"$\eta_{\rm diss} / \eta_0$, $\eta_{\rm kin} / \eta_0$")
    for ax in axes:
        ax.set_xlabel(x_label)
        if over == "n_side":  # log axis, ticked at the sizes run (16^2, 32^2, ...)
            ax.set_xscale("log")
            ax.minorticks_off()
            ax.set_xticks(x, [f"${n}^2$" for n in study[over].values])
        elif categorical:  # legends below: the points of a scheme fill its column
            ax.set_xticks(x, list(study[over].values), rotation=30, ha="right", fontsize=7)
            ax.set_xlim(-0.5, len(x) - 0.5)
            ax.legend(fontsize=6, loc="upper center", bbox_to_anchor=(0.5, -0.42), ncol=2,
                      frameon=False)
            continue
        ax.legend(fontsize=6)
    _title(fig, title, quick_look)
    fig.tight_layout(rect=(0, 0, 1, 0.92))
    return fig


#: file formats figures can be saved in (by suffix)
FORMATS = frozenset(FigureCanvasBase.get_supported_filetypes())


def save(fig, paths) -> None:
    """Write ``fig`` to every path (format from the suffix; atomically) and close it."""
    try:
        for path in map(Path, paths):
            with atomic(path) as tmp:
                fig.savefig(tmp, dpi=150, format=path.suffix.lstrip("."))
    finally:
        plt.close(fig)
