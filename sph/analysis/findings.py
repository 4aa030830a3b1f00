"""The paper's stated findings (Sec. IV), each checked against a campaign summary
(and, for the claims about the kernel support, against a resolution study).

Every value here is computed from the summary; nothing is typed in but the
paper's claims and the tolerances that turn a number into a verdict. A verdict
is "agrees", "disagrees", "not in this grid" when the summary lacks the
points a claim needs, or "undecided" when a point it needs blew up.
"""

from dataclasses import dataclass

import numpy as np
import xarray as xr


@dataclass(frozen=True)
class Finding:
    claim: str
    ours: str
    verdict: str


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


def _decided(summary, mach, used, verdict: str) -> str:
    """``verdict``, or "undecided" if a run at one of the ``used`` eta0 (a mask) blew up."""
    if "failed" not in summary:
        return verdict
    failed = summary["failed"].sel(mach=mach).values == 1
    bad = summary["eta0"].values[failed & np.asarray(used, dtype=bool)]
    if bad.size == 0:
        return verdict
    return "undecided (the run blew up at eta0 = " + ", ".join(f"{e:g}" for e in bad) + ")"


def _near(machs, value):
    close = [m for m in machs if np.isclose(m, value)]
    return close[0] if close else None


def paper_findings(summary: xr.Dataset) -> list[Finding]:
    """The claims of Sec. IV with our value, its error bar and a verdict."""
    machs = summary["mach"].values
    eta0 = summary["eta0"].values
    out = []
    # 1. eta_diss = eta0 throughout (paper: "in good agreement"); tolerance 5% plus 2 sigma
    for mach in machs:
        r, e = _ratio(summary, "eta_diss", mach)
        worst = int(np.argmax(np.abs(r - 1)))
        ok = np.all(np.abs(r - 1) <= 0.05 + 2 * e)
        out.append(Finding(f"Ma {mach:g}: eta_diss = eta0 over the whole range",
                           f"eta_diss/eta0 in [{r.min():.3f}, {r.max():.3f}]; furthest at "
                           f"eta0 = {eta0[worst]:g}: {r[worst]:.3f} +- {e[worst]:.3f}",
                           _decided(summary, mach, np.ones_like(r, bool),
                                    "agrees" if ok else "disagrees (beyond 5% + 2 sigma)")))
    # 2. |eta_kin| < 0.1% of eta0 for eta0 in [1e-2, 1]
    big = (eta0 >= 1e-2 - 1e-12) & (eta0 <= 1 + 1e-12)
    for mach in machs:
        r, e = _ratio(summary, "eta_kin", mach)
        if not big.any():
            out.append(Finding(f"Ma {mach:g}: |eta_kin| < 0.1% of eta0 for eta0 in [1e-2, 1]",
                               "-", "not in this grid"))
            continue
        worst = np.abs(r[big]).max()
        out.append(Finding(f"Ma {mach:g}: |eta_kin| < 0.1% of eta0 for eta0 in [1e-2, 1]",
                           f"max |eta_kin|/eta0 = {worst:.2g}",
                           _decided(summary, mach, big, "agrees" if np.all(
                               np.abs(r[big]) - 2 * e[big] < 1e-3) else "disagrees")))
    # 3. eta_pot about 10% of eta0 at Ma 0.1 for large eta0 (read: 5% to 20%)
    low = _near(machs, 0.1)
    if low is not None and big.any():
        r, e = _ratio(summary, "eta_pot", low)
        out.append(Finding("Ma 0.1: eta_pot about 10% of eta0 for eta0 in [1e-2, 1]",
                           f"eta_pot/eta0 from {r[big].min():.3f} to {r[big].max():.3f}",
                           _decided(summary, low, big, "agrees" if np.all(
                               (r[big] > 0.05) & (r[big] < 0.2)) else "disagrees")))
    # 4. eta_pot/eta0 crosses 1 near 1e-3 (Ma 0.1) and 2e-4 (Ma 3): within a factor 3
    for mach, paper in ((0.1, 1e-3), (3.0, 2e-4)):
        m = _near(machs, mach)
        if m is None:
            continue
        r, _ = _ratio(summary, "eta_pot", m)
        cross = _crossing(eta0, r)
        ok = cross is not None and paper / 3 <= cross <= paper * 3
        out.append(Finding(f"Ma {mach:g}: eta_pot/eta0 crosses 1 at eta0 near {paper:g}",
                           f"crosses at eta0 = {cross:.2g}" if cross else "does not cross 1",
                           _decided(summary, m, np.ones_like(r, bool),
                                    "agrees (within a factor 3)" if ok else "disagrees")))
    # 5. eta_kin > 1000 eta0 near eta0 = 1e-4 at Ma 3
    high = _near(machs, 3.0)
    if high is not None and np.any(np.isclose(eta0, 1e-4)):
        r, e = _ratio(summary, "eta_kin", high)
        i = int(np.flatnonzero(np.isclose(eta0, 1e-4))[0])
        out.append(Finding("Ma 3: eta_kin more than 1000 eta0 at eta0 = 1e-4",
                           f"eta_kin/eta0 = {r[i]:.3g} +- {e[i]:.2g}",
                           _decided(summary, high, np.arange(r.size) == i,
                                    "agrees" if r[i] - 2 * e[i] > 1000 else "disagrees")))
    # 6. density transition at Ma 3 (and none at Ma 0.1): <rho> at the smallest eta0
    #    against eta0 = 1e-2, compared with 10 standard errors
    for mach in machs:
        s = summary.sel(mach=mach)
        rho, err = s["rho_mean"].values, s["rho_mean_stderr"].values
        i0, i1 = int(np.argmin(eta0)), int(np.argmin(np.abs(np.log(eta0 / 1e-2))))
        jump = rho[i0] - rho[i1]
        seen = jump > 0.01 and jump > 10 * np.hypot(err[i0], err[i1])
        expected = bool(np.isclose(mach, 3.0))
        out.append(Finding(f"Ma {mach:g}: " + ("a transition in <rho> at small eta0" if expected
                                               else "no transition in <rho>"),
                           f"<rho>({eta0[i0]:g}) - <rho>({eta0[i1]:g}) = {jump:.4f}",
                           _decided(summary, mach, np.isin(np.arange(eta0.size), [i0, i1]),
                                    "agrees" if seen == expected else "disagrees")))
    # 7. kurtosis above 3 only in the kinetic regime (eta_kin > eta0)
    for mach in machs:
        s = summary.sel(mach=mach)
        kurt, kerr = s["accel_kurtosis"].values, s["accel_kurtosis_stderr"].values
        kinetic = s["eta_kin"].values > s["eta0"].values
        above = kurt - 2 * np.nan_to_num(kerr) > 3.3
        ok = np.array_equal(above, kinetic)
        out.append(Finding(f"Ma {mach:g}: kurtosis above 3 only where eta_kin > eta0",
                           f"kurtosis > 3.3 at eta0 = {', '.join(f'{e:g}' for e in eta0[above]) or 'none'};"
                           f" eta_kin > eta0 at {', '.join(f'{e:g}' for e in eta0[kinetic]) or 'none'}",
                           _decided(summary, mach, np.ones_like(above, bool),
                                    "agrees" if ok else "disagrees")))
    return out


def resolution_findings(resolution: xr.Dataset) -> list[Finding]:
    """The paper's resolution claims against a resolution study (dims kappa, mach, eta0):
    eta_pot tends to zero as h grows, eta_diss does not depend on the resolution."""
    out = []
    kappa = resolution["kappa"].values
    for mach in resolution["mach"].values:
        for eta0 in resolution["eta0"].values:
            s = resolution.sel(mach=mach, eta0=eta0)
            where = f"Ma {mach:g}, eta0 = {eta0:g}"
            pot, pot_err = s["eta_pot"].values / eta0, s["eta_pot_stderr"].values / eta0
            # decreasing: every step down in kappa order within 2 sigma, and the largest
            # kappa below the smallest by more than 2 combined standard errors
            steps_down = np.all(np.diff(pot) <= 2 * np.hypot(pot_err[1:], pot_err[:-1]))
            drop = pot[0] - pot[-1] > 2 * np.hypot(pot_err[0], pot_err[-1])
            short = kappa[s["eta_total_plateau"].values == 0]
            caveat = (f" (no blocking plateau at kappa {', '.join(f'{k:g}' for k in short)}: "
                      "errors are lower bounds)" if short.size else "")
            blown = kappa[s["run_failed"].values == 1] if "run_failed" in s else kappa[:0]

            def decided(verdict, blown=blown):
                return verdict if blown.size == 0 else (
                    "undecided (the run blew up at kappa = "
                    + ", ".join(f"{k:g}" for k in blown) + ")")
            out.append(Finding(f"{where}: eta_pot tends to zero as kappa = h/dx grows",
                               "eta_pot/eta0 = " + ", ".join(
                                   f"{v:.3f} +- {e:.3f} (kappa {k:g})"
                                   for k, v, e in zip(kappa, pot, pot_err)) + caveat,
                               decided("agrees (decreases)" if steps_down and drop
                                       else "disagrees")))
            diss, diss_err = s["eta_diss"].values / eta0, s["eta_diss_stderr"].values / eta0
            spread = diss.max() - diss.min()
            ok = spread <= 0.05 + 2 * np.hypot(diss_err[diss.argmax()], diss_err[diss.argmin()])
            out.append(Finding(f"{where}: eta_diss independent of the resolution",
                               f"eta_diss/eta0 in [{diss.min():.3f}, {diss.max():.3f}] over "
                               f"kappa {kappa.min():g} to {kappa.max():g}",
                               decided("agrees (within 5% + 2 sigma)" if ok else "disagrees")))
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
