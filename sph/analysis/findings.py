"""The paper's stated findings (Sec. IV), each checked against a campaign summary
(and, for the claims about the resolution, against a study over kappa or N).

Every value here is computed from the summary; nothing is typed in but the
paper's claims and the tolerances that turn a number into a verdict. A verdict
is "agrees", "disagrees", "not in this grid" when the summary lacks the
points a claim needs, or "undecided" when a point it needs blew up.
"""

from dataclasses import dataclass

import numpy as np
import xarray as xr
from scipy.stats import chi2

from ..data.contract import STUDIES


@dataclass(frozen=True)
class Finding:
    claim: str
    ours: str
    verdict: str


#: per-point flags of a summary: (variable, value that is good, what a bad value means)
TRUST = (("failed", 0, "blew up"), ("timestep_ok", 1, "failed the time-step check"),
         ("stationary", 1, "drifts"), ("eta_total_plateau", 1, "no blocking plateau"),
         ("energy_balance_ok", 1, "energy balance broken"))


def _distrusted(line: xr.Dataset, dim: str) -> dict[float, list[str]]:
    """Value of ``dim`` -> why the point there cannot carry a verdict (empty: it can),
    for a dataset along ``dim`` only, from the :data:`TRUST` flags it has."""
    reasons = {float(v): [] for v in line[dim].values}
    for name, good, word in TRUST:
        if name in line:
            for v, value in zip(line[dim].values, line[name].values):
                if value != good:
                    reasons[float(v)].append(word)
    return reasons


def distrust(summary: xr.Dataset, mach: float) -> dict[float, list[str]]:
    """eta0 -> why the point at (mach, eta0) cannot carry a verdict (empty: it can)."""
    return _distrusted(summary.sel(mach=mach), "eta0")


def _decided(summary, mach, used, verdict: str) -> str:
    """``verdict``, or "undecided" with the reasons if a point among ``used`` (a mask
    over eta0) cannot carry a verdict."""
    reasons = distrust(summary, mach)
    bad = [f"eta0 = {e:g}: {', '.join(reasons[e])}"
           for e, u in zip(reasons, np.asarray(used, dtype=bool)) if u and reasons[e]]
    return verdict if not bad else "undecided (" + "; ".join(bad) + ")"


def _ratio(summary, name, mach):
    s = summary.sel(mach=mach)
    return s[name].values / s["eta0"].values, s[f"{name}_stderr"].values / s["eta0"].values


def _crossing(eta0, ratio):
    """eta0 where ratio crosses 1, interpolated in log-log; None if it does not."""
    above = ratio > 1
    for i in range(len(eta0) - 1):
        if above[i] != above[i + 1] and ratio[i] > 0 and ratio[i + 1] > 0:
            f = np.log(ratio[i]) / (np.log(ratio[i]) - np.log(ratio[i + 1]))
            return float(np.exp(np.log(eta0[i]) + f * (np.log(eta0[i + 1]) - np.log(eta0[i]))))
    return None


def density_transition(eta0, rho, err):
    """(found, eta0 of the step, the step) of a transition in <rho> against eta0: the
    largest step between neighbouring eta0 must exceed 10 combined standard errors and
    hold at least half of the range <rho> spans over the grid (a jump, not a drift)."""
    steps = np.abs(np.diff(rho))
    k = int(np.argmax(steps))
    significant = steps[k] > 10 * np.hypot(err[k], err[k + 1])
    concentrated = steps[k] >= 0.5 * (rho.max() - rho.min())
    return bool(significant and concentrated), float(np.sqrt(eta0[k] * eta0[k + 1])), float(steps[k])


def _near(machs, value):
    close = [m for m in machs if np.isclose(m, value)]
    return close[0] if close else None


def _absent(claim: str, what: str) -> Finding:
    return Finding(claim, f"needs {what}", "not in this grid")


def paper_findings(summary: xr.Dataset) -> list[Finding]:
    """The claims of Sec. IV with our value, its error bar and a verdict.

    Every claim gets a row: "not in this grid" when the summary lacks the points
    it needs, "undecided" when one of them cannot carry a verdict (:data:`TRUST`).
    """
    machs = summary["mach"].values
    eta0 = summary["eta0"].values
    big = (eta0 >= 1e-2 - 1e-12) & (eta0 <= 1 + 1e-12)
    everywhere = np.ones(eta0.size, bool)
    out = []

    def add(claim, mach, used, ours, ok, agrees="agrees", disagrees="disagrees"):
        out.append(Finding(claim, ours, _decided(summary, mach, used, agrees if ok else disagrees)))

    # 1. eta_diss = eta0 throughout (paper: "in good agreement"); tolerance 5% plus 2 sigma
    for mach in machs:
        r, e = _ratio(summary, "eta_diss", mach)
        worst = int(np.nanargmax(np.abs(r - 1)))
        add(f"Ma {mach:g}: eta_diss = eta0 over the whole range", mach, everywhere,
            f"eta_diss/eta0 in [{np.nanmin(r):.3f}, {np.nanmax(r):.3f}]; furthest at "
            f"eta0 = {eta0[worst]:g}: {r[worst]:.3f} +- {e[worst]:.3f}",
            np.all(np.abs(r - 1) <= 0.05 + 2 * e), disagrees="disagrees (beyond 5% + 2 sigma)")
    # 2. |eta_kin| < 0.1% of eta0 for eta0 in [1e-2, 1]
    for mach in machs:
        claim = f"Ma {mach:g}: |eta_kin| < 0.1% of eta0 for eta0 in [1e-2, 1]"
        if not big.any():
            out.append(_absent(claim, "eta0 in [1e-2, 1]"))
            continue
        r, e = _ratio(summary, "eta_kin", mach)
        add(claim, mach, big, f"max |eta_kin|/eta0 = {np.abs(r[big]).max():.2g}",
            np.all(np.abs(r[big]) - 2 * e[big] < 1e-3))
    # 3. eta_pot about 10% of eta0 at Ma 0.1 for large eta0 (read: 5% to 20%)
    claim = "Ma 0.1: eta_pot about 10% of eta0 for eta0 in [1e-2, 1]"
    low = _near(machs, 0.1)
    if low is None or not big.any():
        out.append(_absent(claim, "Ma 0.1 and eta0 in [1e-2, 1]"))
    else:
        r, _ = _ratio(summary, "eta_pot", low)
        add(claim, low, big, f"eta_pot/eta0 from {r[big].min():.3f} to {r[big].max():.3f}",
            np.all((r[big] > 0.05) & (r[big] < 0.2)))
    # 4. |eta_pot|/eta0 (as Fig. 1 plots it) crosses 1 near 1e-3 (Ma 0.1) and 2e-4 (Ma 3)
    for value, paper in ((0.1, 1e-3), (3.0, 2e-4)):
        claim = f"Ma {value:g}: |eta_pot|/eta0 crosses 1 at eta0 near {paper:g}"
        mach = _near(machs, value)
        if mach is None or eta0.size < 2:
            out.append(_absent(claim, f"Ma {value:g} and two eta0"))
            continue
        r, _ = _ratio(summary, "eta_pot", mach)
        cross = _crossing(eta0, np.abs(r))
        add(claim, mach, everywhere, f"crosses at eta0 = {cross:.2g}" if cross else "does not cross 1",
            cross is not None and paper / 3 <= cross <= paper * 3,
            agrees="agrees (within a factor 3)")
    # 5. eta_kin > 1000 eta0 near eta0 = 1e-4 at Ma 3
    claim = "Ma 3: eta_kin more than 1000 eta0 at eta0 = 1e-4"
    high = _near(machs, 3.0)
    at = np.isclose(eta0, 1e-4)
    if high is None or not at.any():
        out.append(_absent(claim, "Ma 3 and eta0 = 1e-4"))
    else:
        r, e = _ratio(summary, "eta_kin", high)
        i = int(np.flatnonzero(at)[0])
        add(claim, high, at, f"eta_kin/eta0 = {r[i]:.3g} +- {e[i]:.2g}", r[i] - 2 * e[i] > 1000)
    # 6. the kinetic part dominates at the smallest eta0
    smallest = eta0 == eta0.min()
    for mach in machs:
        s = summary.sel(mach=mach, eta0=eta0.min())
        kin, kin_err = float(s["eta_kin"]), float(s["eta_kin_stderr"])
        others = {n: abs(float(s[n])) + 2 * float(s[f"{n}_stderr"]) for n in ("eta_pot", "eta_diss")}
        add(f"Ma {mach:g}: eta_kin dominates at the smallest eta0", mach, smallest,
            f"at eta0 = {eta0.min():g}: eta_kin/eta0 = {kin / eta0.min():.3g}, eta_pot/eta0 = "
            f"{float(s['eta_pot']) / eta0.min():.3g}, eta_diss/eta0 = "
            f"{float(s['eta_diss']) / eta0.min():.3g}",
            all(kin - 2 * kin_err > v for v in others.values()))
    # 7. a density transition at Ma 3 and none at Ma 0.1
    for mach in machs:
        expected = bool(np.isclose(mach, 3.0))
        claim = f"Ma {mach:g}: " + ("a transition in <rho> at small eta0" if expected
                                    else "no transition in <rho>")
        if eta0.size < 3:
            out.append(_absent(claim, "three eta0"))
            continue
        s = summary.sel(mach=mach)
        found, where, step = density_transition(eta0, s["rho_mean"].values,
                                                s["rho_mean_stderr"].values)
        add(claim, mach, everywhere,
            f"largest step of <rho> {step:.4f} near eta0 = {where:.2g}"
            f" ({'a jump' if found else 'no jump'}: > 10 sigma and half the range)",
            found == expected)
    # 8. the kinetic regime sets in near eta0 = 1e-4 at Ma 3 (within a factor 3)
    claim = "Ma 3: the kinetic regime (eta_kin > eta0) sets in near eta0 = 1e-4"
    if high is None or eta0.size < 2:
        out.append(_absent(claim, "Ma 3 and two eta0"))
    else:
        r, e = _ratio(summary, "eta_kin", high)
        kinetic = r - 2 * e > 1
        onset = float(eta0[kinetic].max()) if kinetic.any() else None
        add(claim, high, everywhere,
            f"eta_kin > eta0 up to eta0 = {onset:g}" if onset else "eta_kin < eta0 everywhere",
            onset is not None and 1e-4 / 3 <= onset <= 3e-4, agrees="agrees (within a factor 3)")
    # 9. stretched tails in the PDF of a_x "exclusively in the kinetic regime at Ma 3":
    #    kurtosis > 3.3 (beyond 2 sigma) exactly where eta_kin > eta0 at Ma 3, nowhere at Ma 0.1
    for mach in machs:
        s = summary.sel(mach=mach)
        kurt, kerr = s["accel_kurtosis"].values, s["accel_kurtosis_stderr"].values
        kinetic = s["eta_kin"].values > s["eta0"].values
        above = kurt - 2 * np.nan_to_num(kerr) > 3.3
        expected = kinetic if np.isclose(mach, 3.0) else np.zeros_like(kinetic)
        claim = (f"Ma {mach:g}: stretched tails in the PDF of a_x (kurtosis > 3) exactly where "
                 "eta_kin > eta0" if np.isclose(mach, 3.0) else
                 f"Ma {mach:g}: no stretched tails in the PDF of a_x (kurtosis 3)")
        ours = (f"kurtosis > 3.3 at eta0 = {', '.join(f'{e:g}' for e in eta0[above]) or 'none'};"
                f" eta_kin > eta0 at {', '.join(f'{e:g}' for e in eta0[kinetic]) or 'none'}")
        if np.isnan(kurt).any():
            out.append(Finding(claim, ours, "undecided (no kurtosis at eta0 = " + ", ".join(
                f"{e:g}" for e in eta0[np.isnan(kurt)]) + ": too few samples)"))
            continue
        add(claim, mach, everywhere, ours, np.array_equal(above, expected))
    # 10. the velocity PDF is Gaussian at both Mach numbers (kurtosis 3 within 10% + 2 sigma)
    for mach in machs:
        claim = f"Ma {mach:g}: the velocity PDF is Gaussian"
        if "velocity_kurtosis" not in summary:
            out.append(_absent(claim, "velocity samples"))
            continue
        s = summary.sel(mach=mach)
        kurt, kerr = s["velocity_kurtosis"].values, s["velocity_kurtosis_stderr"].values
        if np.isnan(kurt).any():
            out.append(Finding(claim, "-", "undecided (too few velocity samples)"))
            continue
        worst = int(np.argmax(np.abs(kurt - 3)))
        add(claim, mach, everywhere,
            f"kurtosis of c_x in [{kurt.min():.2f}, {kurt.max():.2f}]; furthest at eta0 = "
            f"{eta0[worst]:g}: {kurt[worst]:.2f} +- {kerr[worst]:.2f}",
            np.all(np.abs(kurt - 3) <= 0.3 + 2 * kerr), agrees="agrees (within 10% + 2 sigma)")
    # 11. beyond the paper, the model's own law: the Eq. (5) force divides by rho_i rho_j,
    #     so where clustering raises the SPH density above the number density m N / V
    #     = rho0, eta_diss falls as (rho0 / <rho>)^2. Outside the kinetic regime (where the
    #     flow is nearly affine) eta_diss <rho>^2 / rho0^2 = eta0 within 3% + 2 sigma.
    rho0 = float(summary.attrs["rho0"])
    for mach in machs:
        s = summary.sel(mach=mach)
        claim = (f"beyond the paper, Ma {mach:g}: eta_diss = eta0 (rho0 / <rho>)^2 where "
                 "eta_kin < eta0")
        calm = s["eta_kin"].values < s["eta0"].values
        if not calm.any():
            out.append(_absent(claim, "a point with eta_kin < eta0"))
            continue
        scale = (s["rho_mean"].values / rho0) ** 2
        r, e = _ratio(summary, "eta_diss", mach)
        scaled, scaled_err = r * scale, e * scale
        worst = int(np.flatnonzero(calm)[np.argmax(np.abs(scaled[calm] - 1))])
        add(claim, mach, calm,
            f"eta_diss <rho>^2 / (rho0^2 eta0) in [{scaled[calm].min():.3f}, "
            f"{scaled[calm].max():.3f}] (eta_diss/eta0 in [{r[calm].min():.3f}, "
            f"{r[calm].max():.3f}]); furthest at eta0 = {eta0[worst]:g}: "
            f"{scaled[worst]:.3f} +- {scaled_err[worst]:.3f}",
            np.all(np.abs(scaled[calm] - 1) <= 0.03 + 2 * scaled_err[calm]),
            agrees="agrees (within 3% + 2 sigma)")
    out.append(replica_finding(summary))
    return out


#: two-sided probability outside which a replica spread contradicts the blocking errors
REPLICA_ALPHA = 1e-3


def replica_finding(summary: xr.Dataset) -> Finding:
    """Beyond the paper: the blocking errors are honest if the spread of independent
    replicas matches them. With n replicas, (n - 1) sd^2 / se^2 is chi-square with n - 1
    degrees of freedom for honest errors; every viscosity at every point with at least 3
    replicas must lie inside its central 1 - REPLICA_ALPHA interval."""
    claim = "beyond the paper: the blocking errors match the spread of independent replicas"
    if "replica_count" not in summary or not (summary["replica_count"] >= 3).any():
        return _absent(claim, "a point with 3 replicas (config key replicas)")
    parts, ok, used = [], True, []
    for mach in summary["mach"].values:
        for eta0 in summary["eta0"].values:
            s = summary.sel(mach=mach, eta0=eta0)
            n = int(s["replica_count"])
            if n < 3:
                continue
            k = n - 1
            low, high = (np.sqrt(chi2.ppf(q, k) / k) for q in (REPLICA_ALPHA / 2, 1 - REPLICA_ALPHA / 2))
            ratios = {c: float(s[f"{c}_replica_sd"]) / float(s[f"{c}_run_stderr"])
                      for c in ("eta_kin", "eta_pot", "eta_diss", "eta_total")}
            ok = ok and all(low <= r <= high for r in ratios.values())
            used.append((mach, eta0))
            parts.append(f"Ma {mach:g}, eta0 = {eta0:g} ({n} replicas, allowed {low:.2f}-{high:.2f}): "
                         + ", ".join(f"{c} {r:.2f}" for c, r in ratios.items()))
    why = {(m, e): distrust(summary, m)[float(e)] for m, e in used}
    reasons = [f"Ma {m:g}, eta0 = {e:g}: {', '.join(w)}" for (m, e), w in why.items() if w]
    verdict = "agrees" if ok else "disagrees"
    return Finding(claim, "replica sd / blocking error: " + "; ".join(parts),
                   verdict if not reasons else "undecided (" + "; ".join(reasons) + ")")


def study_findings(study: xr.Dataset, over: str) -> list[Finding]:
    """The paper's claims about the resolution against a study over ``over`` (dims
    ``over``, mach, eta0; :data:`STUDIES`): eta_diss does not depend on it; for eta0 in
    [1e-2, 1], eta_kin stays below 0.1% of eta0 ("very weakly dependent on both N and
    the number of neighbours"); over kappa, eta_pot tends to zero as h grows. A run that
    blew up, drifts, has no blocking plateau or breaks the energy balance (the
    :data:`TRUST` flags) makes the claims at its (mach, eta0) "undecided"."""
    if over not in ("kappa", "n_side"):  # the paper says nothing of other SPH schemes
        raise ValueError(f"over = {over!r}: the paper's claims are over one of kappa, n_side")
    out = []
    values = study[over].values
    label = STUDIES[over].label
    named = label.split(" ")[0]
    flags = study.rename({"run_failed": "failed"}) if "run_failed" in study else study
    for mach in study["mach"].values:
        for eta0 in study["eta0"].values:
            s = flags.sel(mach=mach, eta0=eta0)
            where = f"Ma {mach:g}, eta0 = {eta0:g}"
            bad = [f"{named} = {k:g}: {', '.join(why)}"
                   for k, why in _distrusted(s, over).items() if why]

            def decided(verdict, bad=bad):
                return verdict if not bad else "undecided (" + "; ".join(bad) + ")"

            def ratio(name, s=s, eta0=eta0):
                return s[name].values / eta0, s[f"{name}_stderr"].values / eta0
            if over == "kappa":
                pot, pot_err = ratio("eta_pot")
                # decreasing: every step down in kappa order within 2 sigma, and the largest
                # kappa below the smallest by more than 2 combined standard errors
                steps_down = np.all(np.diff(pot) <= 2 * np.hypot(pot_err[1:], pot_err[:-1]))
                drop = pot[0] - pot[-1] > 2 * np.hypot(pot_err[0], pot_err[-1])
                out.append(Finding(f"{where}: eta_pot tends to zero as kappa = h/dx grows",
                                   "eta_pot/eta0 = " + ", ".join(
                                       f"{v:.3f} +- {e:.3f} (kappa {k:g})"
                                       for k, v, e in zip(values, pot, pot_err)),
                                   decided("agrees (decreases)" if steps_down and drop
                                           else "disagrees")))
            diss, diss_err = ratio("eta_diss")
            spread = diss.max() - diss.min()
            ok = spread <= 0.05 + 2 * np.hypot(diss_err[diss.argmax()], diss_err[diss.argmin()])
            out.append(Finding(f"{where}: eta_diss independent of {label}",
                               f"eta_diss/eta0 in [{diss.min():.3f}, {diss.max():.3f}] over "
                               f"{named} {values.min():g} to {values.max():g}",
                               decided("agrees (within 5% + 2 sigma)" if ok else "disagrees")))
            if 1e-2 - 1e-12 <= eta0 <= 1 + 1e-12:
                kin, kin_err = ratio("eta_kin")
                out.append(Finding(
                    f"{where}: eta_kin below 0.1% of eta0 at every {label}",
                    f"|eta_kin|/eta0 up to {np.abs(kin).max():.2g} over {named} "
                    f"{values.min():g} to {values.max():g}",
                    decided("agrees" if np.all(np.abs(kin) - 2 * kin_err < 1e-3)
                            else "disagrees")))
    return out


def findings_html(findings: list[Finding], title: str) -> str:
    """A self-contained HTML table, for the report."""
    from html import escape
    def css(verdict: str) -> str:
        return next((c for word, c in (("agrees", "ok"), ("undecided", "undecided"),
                                       ("not in", "undecided")) if verdict.startswith(word)), "bad")

    rows = "".join(f"<tr><td>{escape(x.claim)}</td><td>{escape(x.ours)}</td>"
                   f"<td class='{css(x.verdict)}'>{escape(x.verdict)}</td></tr>" for x in findings)
    return ("<!DOCTYPE html><html><head><meta charset='utf-8'><title>" + escape(title) +
            "</title><style>td,th{border:1px solid #999;padding:4px}table{border-collapse:"
            "collapse}.ok{color:#070}.bad{color:#b00}.undecided{color:#a60}</style></head><body><h2>" + escape(title) +
            "</h2><table><tr><th>claim (paper, Sec. IV)</th><th>ours (this campaign)</th>"
            "<th>verdict</th></tr>" + rows + "</table></body></html>\n")
