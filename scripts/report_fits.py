"""The report's sections on the fits and the paper's claims: the binary law (Eqs. 2-4), the CLM
runs against it and against `dst predict`, the state variable, the compressibility and DST at
constant phi. Each section writes its lines with w() and adds its one-line verdict to brief."""
import glob
import json
import math
import os
import statistics
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "figures"))
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "python"))
import dstfig  # noqa: E402
import flow_figures  # noqa: E402  (the state-variable comparison, shared with figure s8)
from dst_results import paper  # noqa: E402

from report_common import PAPER_B, fmt  # noqa: E402


def b_systematic(law, low_j_law):
    """The systematic error of a two-stage b (docs/fitting.md): the largest shift of b
    over the fitter's variants (unweighted, each group left out; FIT.json
    b_systematics) and the fit restricted to J <= 0.01 (fits/binary_low_J.json), or
    None where no variant is determined."""
    shifts = []
    syst = (law.get("b_systematics") or {}).get("systematic")
    if syst is not None:
        shifts.append(syst)
    if low_j_law and low_j_law.get("determined"):
        shifts.append(abs(low_j_law["b"]["value"] - law["b"]["value"]))
    return max(shifts) if shifts else None


def b_verdicts(fit, fit_low_j=None):
    """Each b of the two-stage fit (the paper's estimator) against the paper's, by the
    rule of the test paper.b_exponents (python/dst_results/paper.py): a list of
    (key, our value as text, verdict, sentence). The systematic spread over the
    variants is quoted beside the statistical interval, as its own error; the
    verdict is the statistical interval's, as the rule fixed before the data says."""
    out = []
    for key, paper_b in PAPER_B.items():
        law = fit.get("two_stage", {}).get(key[2:], {})
        if not law.get("determined"):
            out.append((key, "not determined", "cannot tell",
                        f"{key} not determined by the two-stage fit ({law.get('reason', '?')}): cannot tell"))
            continue
        e = law["b"]
        low, high, kind = paper.b_interval(law)
        verdict, low, high = paper.b_interval_verdict(low, high, paper_b)
        ends = f"[{'–∞' if low is None else f'{low:.2f}'}, {'∞' if high is None else f'{high:.2f}'}]"
        syst = b_systematic(law, ((fit_low_j or {}).get("two_stage") or {}).get(key[2:]))
        ours = (f"{e['value']:.2f} ± {e['err']:.2g}, 95 % {ends} ({kind})"
                + ("" if syst is None else f", systematic ± {syst:.2g}"))
        out.append((key, ours, verdict, f"{key} = {ours}: "
                     + {"agrees": f"agrees with {paper_b}", "differs": f"differs from {paper_b}",
                        "cannot tell": f"cannot tell (the interval is unbounded or wider than "
                                       f"±{paper.MAX_HALF_WIDTH:.0%} of {paper_b})"}[verdict]))
    return out


def joint_bs(fit):
    """The b exponents of the joint fit, as text."""
    return ", ".join(f"{key} = {fmt(fit.get(key), 2)}" for key in PAPER_B)


def two_stage_bs(fit):
    """The b exponents of a FIT.json's two-stage fits, as text."""
    stages = fit.get("two_stage", {})
    return ", ".join(f"b_{q} = {fmt(stages.get(q, {}).get('b'), 2)}" if stages.get(q, {}).get("determined")
                     else f"b_{q} not determined" for q in ("phic", "k", "m"))


def constant_m_test(fit):
    """Do the groups' m depend on chi_f at all? The weighted mean of the determined
    groups' m and the chi^2 of that one constant, with its p-value: b_m describes how
    m goes from m_nf to m_f, so when one m fits every group b_m has nothing to fit."""
    ms = [(g["m"]["value"], g["m"]["err"]) for g in (fit or {}).get("groups", [])
          if g.get("determined") and g.get("m", {}).get("err", 0) > 0]
    if len(ms) < 3:
        return None
    wts = [1 / e ** 2 for _, e in ms]
    mean = sum(wt * m for (m, _), wt in zip(ms, wts)) / sum(wts)
    chi2 = sum(((m - mean) / e) ** 2 for m, e in ms)
    dof = len(ms) - 1
    # upper tail of chi^2 with dof degrees of freedom (regularised gamma, series)
    x, a = chi2 / 2, dof / 2
    term = total = 1 / a
    for n in range(1, 500):
        term *= x / (a + n)
        total += term
    p = 1 - math.exp(-x + a * math.log(x) - math.lgamma(a)) * total if x > 0 else 1.0
    return mean, 1 / math.sqrt(sum(wts)), chi2, dof, max(p, 0.0)


def binary_fit_section(w, R, brief, claims):
    fit = dstfig.read_json(os.path.join(R, "fits", "binary.json"))
    w("## Binary fits (paper Eqs. 2–4)\n")
    if not fit:
        w("No binary fit yet.\n")
    else:
        rf = fit.get("row_filter")
        if rf:
            w(f"Rows with J ≤ {rf['max_J']:g} ({rf['rows_dropped']} rows at higher J left out: Eq. 2 "
              "is a law near jamming, and those runs are not at steady pressure, see below).\n")
        chi2_of = "the joint fit" if fit.get("method") == "joint" else "the two-stage combination fits"
        w(f"Method: **{fit.get('method')}** (the joint fit: "
          f"{fit.get('joint', {}).get('reason') or 'determined'}); reduced χ² of {chi2_of}: "
          f"{json.dumps(fit.get('reduced_chi2'))}. Every error below is scaled by the "
          "Birge ratio √max(1, χ²_red) of its fit (`error_scale` in FIT.json, docs/fitting.md): where the "
          "points scatter more than their errors allow, the parameters are known no better than that.\n")
        if not fit.get("determined"):
            w("**The combination laws are not all determined** (the fitter refuses to report "
              "numbers it cannot support). Two-stage fits of each quantity against χ_f, where "
              "determined:\n")
            w("| quantity | frictional | frictionless | b | paper b | state |\n|---|---|---|---|---|---|")
            for q in ("phic", "k", "m"):
                t = fit.get("two_stage", {}).get(q, {})
                if t.get("determined"):
                    w(f"| {q} | {fmt(t['frictional'])} | {fmt(t['frictionless'])} | {fmt(t['b'], 2)} | "
                      f"{PAPER_B['b_' + q]} | determined (reduced χ² {t['solver']['reduced_chi2']:.1f}, "
                      f"errors ×{t['solver'].get('error_scale', 1):.1f}) |")
                else:
                    w(f"| {q} | | | | {PAPER_B['b_' + q]} | not determined: {t.get('reason', '?')} |")
            w("")
        w("| quantity | dst | paper | literature (2D disks) |\n|---|---|---|---|")
        lit = paper.LITERATURE_DETAIL
        for key in ("b_phic", "b_k", "b_m", "phic_f", "phic_nf", "k_f", "k_nf", "m_f", "m_nf"):
            w(f"| {key} | {fmt(fit.get(key), 4 if key.startswith('phic') else 3)} | {PAPER_B.get(key, '')} | {lit.get(key, '')} |")
        w("")
        w("Per group (η/η0 = k (φc − φ)^−m, Eq. 2). " + (
            "Each point is weighted by its η error and its φ error propagated through Eq. 2 "
            "(effective variance, docs/fitting.md): near φc the φ errors of 0.0005–0.002 weigh as "
            "much as η's 3 %." if "propagated" in str(fit.get("phi_errors", "")) else
            "φ is treated as exact.") + "\n")
        w("| N_f | χ_f | points | φc | k | m | reduced χ² |\n|---|---|---|---|---|---|---|")
        for g in fit.get("groups", []):
            if g.get("determined"):
                chi2 = g.get("solver", {}).get("reduced_chi2")
                w(f"| {g['group']} | {g['chi']['value']:.3f} | {g['points']} | {fmt(g['phic'], 4)} | "
                  f"{fmt(g['k'])} | {fmt(g['m'])} | {'' if chi2 is None else f'{chi2:.1f}'} |")
            else:
                w(f"| {g['group']} | | {g.get('points')} | not determined: {g.get('reason')} | | |")
        w("")
        verdicts = b_verdicts(fit, dstfig.read_json(os.path.join(R, "fits", "binary_low_J.json")))
        verdict = [sentence for _, _, _, sentence in verdicts]
        for key, ours, state, _ in verdicts:
            claims.append((f"{key} ≈ {PAPER_B[key]:g} (Eq. 3; the two-stage fit, as the paper fits)", ours, state))
        if fit.get("method") == "joint" and fit.get("two_stage"):
            # Both estimates of the same table: where they differ by more than their
            # errors, Eq. 2 with the combination laws does not describe every group.
            w("The two-stage fits of the same table (each quantity's per-group values fitted against "
              f"χ_f): {two_stage_bs(fit)}. Where the two estimates differ by more than their errors, Eq. 2 "
              "with the combination laws does not describe every group at once (the joint fit's reduced "
              f"χ² is {fit.get('reduced_chi2'):.1f}).\n")
        brief.append("**b exponents** (the paper's estimator, the two-stage fit of the binary series, 95 % "
                     "intervals): " + "; ".join(verdict) + f". Our joint fit, beside it: {joint_bs(fit)}.")
        lit_brief = []
        for key, lit_text in paper.LITERATURE.items():
            e = fit.get(key)
            if isinstance(e, dict) and e.get("value") is not None:
                lit_brief.append(f"{key} = {e['value']:.3f} ± {e['err']:.3f} (2D literature {lit_text})")
        if lit_brief:
            brief.append("**Jamming points:** " + "; ".join(lit_brief) + ".")
        w("**Agreement with the paper** (its own procedure: Eq. 2 per χ_f group, then Eq. 3 for φc, k and m, "
          "i.e. our two-stage fit; 95 % intervals): " + "; ".join(verdict) + f". Our joint fit, beside it: "
          f"{joint_bs(fit)} (reduced χ² {fit.get('reduced_chi2') or float('nan'):.1f}). The test "
          "`paper.b_exponents` (label `paper`, `make test-paper`) applies the same rule, fixed before the "
          f"low-J data: each 95 % interval must contain the paper's value and be at most "
          f"{100 * paper.MAX_HALF_WIDTH:.0f} % of it wide on each side, a wider one \"cannot tell\" and fails; "
          "it is kept out of `make test` and CI for that reason, and the tests are not tuned to the data.\n")
    return fit


def binary_fit_variants_section(w, R, fit):
    fit_low = dstfig.read_json(os.path.join(R, "fits", "binary_low_J.json"))
    if fit_low:
        w("The same fit restricted to J ≤ 0.01, `fits/binary_low_J.json` (Eq. 2 is a law near "
          "jamming): " + ", ".join(f"{k} = {fmt(fit_low.get(k), 2)}" for k in ("b_phic", "b_k", "b_m", "phic_f", "phic_nf"))
          + f" (method {fit_low.get('method')}; {fit_low.get('reason') or 'determined'}). Its two-stage fits: "
          + two_stage_bs(fit_low) + ".")
        bad = [g for g in fit_low.get("groups", []) if not g.get("determined")]
        if bad:
            w(f" {len(bad)} of {len(fit_low['groups'])} groups are not determined there: "
              + "; ".join(f"N_f = {g['group']}: {g.get('reason')}" for g in bad) + ".")
        w("")
    tests = [(label, constant_m_test(f)) for label, f in (("all J", fit), ("J ≤ 0.01", fit_low))]
    tests = [(label, t) for label, t in tests if t]
    if tests:
        w("**Does m depend on χ_f at all?** b_m says how m goes from m_nf to m_f; it can only be "
          "measured where the groups' m differ. One m for every group (weighted mean, χ² of the "
          "constant): " + "; ".join(f"{label}: m = {t[0]:.2f} ± {t[1]:.2f}, χ² = {t[2]:.1f} for {t[3]} "
                                    f"degrees of freedom (p = {t[4]:.2g}, "
                                    + ("m changes with χ_f" if t[4] < 0.01 else "consistent with one m: b_m is "
                                       "undefined there, whatever the paper's 2.2") + ")"
                                    for label, t in tests) + ".\n")


def clm_vs_binary_section(w, tables, fit, brief, claims):
    # CLM data against the binary fit's Eq. 4 at the measured phi and chi_f
    w("## CLM runs against the binary-fit prediction\n")
    clm_rows = tables["clm_pd"] + tables["clm_gd"]
    if fit and clm_rows and not dstfig.laws_complete(fit):
        w("Not available: the comparison needs binary laws φc(χ), k(χ), m(χ) "
          "(see above).\n")
    elif fit and clm_rows:
        d = []
        above = 0  # runs whose eta exceeds Eq. 4's
        within = within_laws = laws_unbounded = 0
        draws = dstfig.drawn_laws(fit)
        for r in clm_rows:
            res, sigma, band = dstfig.eq4_residual(fit, draws, r, r["chi_f"])
            if math.isfinite(res):
                d.append(abs(res))
                above += res > 0
                within += d[-1] <= 2 * sigma
                # and with the laws' errors: the spread of ln eta over drawn laws
                if draws:
                    if math.isfinite(band):
                        within_laws += d[-1] <= 2 * math.hypot(sigma, band)
                    else:
                        laws_unbounded += 1  # over 15.87 % of the drawn laws jam at this phi
        if not fit.get("determined"):
            laws = fit.get("laws", {})
            w("The binary combination fit is not fully determined, so Eq. 4 is evaluated with the "
              "laws `fits/binary.json` lists under `laws`: "
              + "; ".join(f"{q}: {laws[q]['form']}" + (f" (b = {laws[q]['b']:.2f}, {laws[q]['source']})"
                                                         if laws[q]["form"] == "combination" else
                                                         " between the groups' values")
                          for q in ("phic", "k", "m") if isinstance(laws.get(q), dict)) + ".\n")
        if d:
            counted, agreeing = (len(d) - laws_unbounded, within_laws) if draws else (len(d), within)
            claims.append(("CLM runs fall on the binary law η(φ, χ_f) at their measured χ_f (Eq. 4; "
                           "'astonishing' agreement)",
                           f"median |Δ ln η| = {statistics.median(d):.2f}; {agreeing} of {counted} within 2σ"
                           + (" (laws' errors included)" if draws else ""),
                           paper.within_errors_verdict(agreeing, counted)))
            big = sum(1 for x in d if x > math.log(1.25))
            brief.append(f"**CLM against the binary law at the measured χ_f** (Eq. 4): median |Δ ln η| = "
                         f"{statistics.median(d):.2f}, worst {max(d):.2f} ({len(d)} runs; the CLM is the more "
                         f"viscous in {above}). The paper finds them on one curve.")
            w(f"{len(d)} CLM runs with φ below the predicted φc(χ_f): median |Δ ln η| = "
              f"{statistics.median(d):.3f}, worst {max(d):.3f}; the measured η is the larger in {above} of "
              f"{len(d)}; {big} of {len(d)} differ by more "
              f"than 25 %; {within} of {len(d)} agree within 2σ of the run's own error (η error "
              "and φ error propagated through Eq. 4)"
              + (f", {within_laws} of {len(d) - laws_unbounded} when the fitted laws' errors are added (200 "
                 "draws of φc, k, m from `laws.covariance`, as `dst predict` draws them"
                 + (f"; {laws_unbounded} runs where over 15.87 % of the draws jam are left out" if laws_unbounded
                    else "") + ")" if draws else
                 "; the fitted laws' errors are not included (the FIT.json has no `laws.covariance`)")
              + ". The paper calls its agreement 'astonishing'. `figures/paper/s7_clm_vs_binary_law` draws "
              "ln(η/η_Eq.4) of every run against its χ_f.\n")
            excess_lines(w, clm_rows, tables["binary"], fit)
        else:
            w("No CLM run falls below the fitted φc(χ_f).\n")
    else:
        w("Not available yet: the CLM families are still being computed (see Families).\n")


def excess_lines(w, clm_rows, binary_rows, fit):
    """The same excess as Δφ at equal η and χ_f, and as Δμ at equal J and χ_f (issue 20;
    figure s9_clm_excess): a log η–φ plot such as the paper's Fig. 2 shows a Δ ln η of
    0.3 as a small sideways step near jamming."""
    dphi = [(r["J"], *dstfig.clm_excess_at_equal_eta(fit, r)) for r in clm_rows]
    dphi = [p for p in dphi if math.isfinite(p[1])]
    dmu = []
    for r in clm_rows:
        mu_bin, mu_bin_err = dstfig.binary_mu_at(binary_rows, r["J"], r["chi_f"])
        if math.isfinite(mu_bin):
            dmu.append((r["J"], r["mu"] - mu_bin, math.hypot(r["mu_err"], mu_bin_err)))
    if not dphi and not dmu:
        return
    low_J = min(r["J"] for r in clm_rows) * 10 ** 0.51  # the lowest two J of the series

    def summary(points, digits):
        near = [p[1] for p in points if p[0] <= low_J]
        return (f"median {statistics.median(p[1] for p in points):+.{digits}f} over {len(points)} runs, "
                f"{sum(abs(p[1]) > 2 * p[2] for p in points)} of them beyond 2σ"
                + (f"; {statistics.median(near):+.{digits}f} at the lowest two J ({len(near)} runs)" if near else ""))
    w("The same excess in the paper's variables (`figures/paper/s9_clm_excess`): at equal η and χ_f the "
      "CLM run sits at Δφ = φ − φ_law(η) " + (summary(dphi, 4) if dphi else "(none)")
      + "; at equal J and χ_f its μ exceeds the binary runs' (linear in χ_f between them) by Δμ "
      + (summary(dmu, 3) if dmu else "(none)") + ".\n")


def clm_shifted_section(w, records, fit, brief):
    """The LF_DEM reading of the CLM (friction.model clm_shifted, cap mu (f_n - f_cl))
    against the paper's (clm, cap mu f_n), run by run at the same state point and seed
    (both physics version 4), and both against the binary law at their measured chi_f:
    how much of the CLM's excess is the jump of the cap at f_cl (issue 20)."""
    w("## The LF_DEM cap: how much of the CLM excess is the jump at f_cl?\n")
    shifted = [r for r in records if "paper_clm_shifted" in r["families"]]
    if not shifted:
        w("Not run yet (`dst make workflows/paper.yaml clm_shifted`).\n")
        return

    def state_point(r):
        c = r["config"]
        return (round(c["friction"]["fcl"], 12), round(c["control"]["J"], 12), c["system"]["seed"],
                r["physics_version"])
    clm = {state_point(r): r for r in records if "paper_clm_pd" in r["families"]}
    w("| f_cl/(P d) | J | seed | η/η0 clm_shifted | η/η0 clm | Δ ln η | χ_f shifted / clm | "
      "ln(η/η_Eq.4) shifted / clm |\n|---|---|---|---|---|---|---|---|")
    residuals = []  # (shifted, clm) against the binary law, where both runs exist
    for r in sorted(shifted, key=state_point):
        fcl, J, seed, _ = state_point(r)
        a = r["summary"]
        b = clm.get(state_point(r), {}).get("summary")
        res_a = (dstfig.eq4_residual(fit, [], a, a["chi_f"])[0] if fit and dstfig.laws_complete(fit)
                 else float("nan"))
        if b is None:
            w(f"| {fcl:g} | {J:.3g} | {seed} | {a['eta']:.4g} ± {a['eta_err']:.2g} | not run yet | | "
              f"{a['chi_f']:.3f} / | {res_a:+.3f} / |")
            continue
        res_b = dstfig.eq4_residual(fit, [], b, b["chi_f"])[0] if fit and dstfig.laws_complete(fit) else float("nan")
        d = math.log(a["eta"] / b["eta"])
        d_err = math.hypot(a["eta_err"] / a["eta"], b["eta_err"] / b["eta"])
        w(f"| {fcl:g} | {J:.3g} | {seed} | {a['eta']:.4g} ± {a['eta_err']:.2g} | {b['eta']:.4g} ± "
          f"{b['eta_err']:.2g} | {d:+.3f} ± {d_err:.3f} | {a['chi_f']:.3f} / {b['chi_f']:.3f} | "
          f"{res_a:+.3f} / {res_b:+.3f} |")
        if math.isfinite(res_a) and math.isfinite(res_b):
            residuals.append((res_a, res_b))
    w("")
    w("Each clm_shifted run (physics version 4) beside the paper_clm_pd run of the same state point and "
      "seed (version 4 too, where done). ln(η/η_Eq.4) is the excess over the binary law at the run's "
      "measured φ and χ_f (the binary fit of `fits/binary.json`, still version 3: the two columns share "
      "that law, so their difference is the cap's).")
    if residuals:
        med_a = statistics.median(x for x, _ in residuals)
        med_b = statistics.median(y for _, y in residuals)
        removed = 1 - med_a / med_b if med_b else float("nan")
        w(f" Over the {len(residuals)} pairs the median excess is {med_a:+.3f} with the LF_DEM cap against "
          f"{med_b:+.3f} with the paper's: the cap removes {100 * removed:.0f} % of it.\n")
        brief.append(f"**The LF_DEM cap** μ(f_n − f_cl): median excess over the binary law {med_a:+.2f} against "
                     f"{med_b:+.2f} for the paper's CLM ({len(residuals)} pairs; {100 * removed:.0f} % removed).")
    else:
        w(" No pair yet: the paper_clm_pd runs at these state points are still being re-run on version 4.\n")


def clm_prediction_section(w, R, tables, fit, brief, claims):
    # The paper's claim proper: chi_f(f_cl/Pd, J) and phi(chi_f, J) of the CLM fit with
    # Eq. 4 of the binary fit predict each protocol's flow curve (dst predict, with bands).
    w("## CLM runs against the full prediction (`dst predict`)\n")
    compared = []
    unbounded = 0
    for name, col, pred_file in (("clm_pd", "fcl", "const_fcl_pd.csv"), ("clm_gd", "fcl_gd", "const_fcl_gd.csv")):
        curves = dstfig.read_csv(os.path.join(R, "predictions", pred_file))
        if not curves or "ln_eta_err" not in curves[0]:
            continue
        param = next(iter(curves[0]))  # the first column names the curve (fcl_pd or fcl_gd)
        for r in tables[name]:
            if r.get("termination") not in ("completed", "target_error_reached"):
                continue
            at = dstfig.curve_at([c for c in curves if abs(c[param] - r[col]) <= 1e-9 * abs(r[col])], r["J"])
            if at is None:
                continue
            s_eta, s_phi, s_chi = at["ln_eta_sigma"], at["phi_sigma"], at["chi_f_sigma"]
            if not math.isfinite(s_eta):
                unbounded += 1  # drawn models jam here: nothing to compare
                continue
            d_eta = abs(math.log(r["eta"]) - at["ln_eta"])
            d_phi = abs(r["phi"] - at["phi"])
            d_chi = abs(r["chi_f"] - at["chi_f"])
            compared.append((d_eta, d_eta <= 2 * math.hypot(r["eta_err"] / r["eta"], s_eta),
                             d_phi, d_phi <= 2 * math.hypot(r["phi_err"], s_phi), s_eta, s_phi,
                             d_chi, d_chi <= 2 * math.hypot(r["chi_f_err"], s_chi), s_chi))
    if compared:
        n = len(compared)
        claims.append(("χ_f(f_cl/(P d), J), Eq. phi and Eq. 4 predict every CLM protocol's flow curve",
                       f"median |Δ ln η| = {statistics.median(c[0] for c in compared):.2f}; "
                       f"{sum(c[1] for c in compared)} of {n} runs within 2σ (bands included)",
                       paper.within_errors_verdict(sum(c[1] for c in compared), n)))
        brief.append(f"**CLM against the full prediction** (`dst predict`, the test `paper.d_family_data`): "
                     f"median |Δ ln η| = {statistics.median(c[0] for c in compared):.2f}, "
                     f"{sum(c[1] for c in compared)} of {n} runs within 2σ.")
        w(f"Each CLM run against its protocol's predicted curve at its J (`predictions/const_fcl_pd.csv`, "
          f"`const_fcl_gd.csv`: χ_f from the CLM fit, φ from Eq. phi, η from the binary fit's Eq. 4; one-sigma bands "
          f"from 200 drawn models, docs/fitting.md). {n} runs: median |Δ ln η| = "
          f"{statistics.median(c[0] for c in compared):.3f}, {sum(c[1] for c in compared)} of {n} within 2σ "
          f"(run error and band combined; median band σ(ln η) = {statistics.median(c[4] for c in compared):.3f}); "
          f"median |Δφ| = {statistics.median(c[2] for c in compared):.4f}, {sum(c[3] for c in compared)} of {n} "
          f"within 2σ (median band σ(φ) = {statistics.median(c[5] for c in compared):.4f}); median |Δχ_f| = "
          f"{statistics.median(c[6] for c in compared):.3f}, {sum(c[7] for c in compared)} of {n} within 2σ "
          f"(median band σ(χ_f) = {statistics.median(c[8] for c in compared):.3f}). With honest errors "
          "about 95 % would be; `paper.d_family_data` asks for the binomial 1 % quantile of that"
          + (f". {unbounded} more runs sit where the band is unbounded (over 15.87 % of the drawn models jam) "
             "and are not counted" if unbounded else "") + ".\n")
        # Which stage misses: redo the prediction with the measured chi_f in place of the
        # chi_f model (Eq. phi at the run's chi_f and J, then Eq. 4 there).
        clm = dstfig.read_json(os.path.join(R, "fits", "clm.json")) or {}
        pm = clm.get("phi_model") or {}
        kprime = dstfig.law_from_entry(pm.get("kprime_law"))
        if kprime and all(isinstance(pm.get(k), dict) for k in ("phic_f", "phic_nf", "b_phic", "exponent")):
            pf, pnf, pb = pm["phic_f"]["value"], pm["phic_nf"]["value"], pm["b_phic"]["value"]
            e = pm["exponent"]["value"]
            d_phi_m, d_eta_m = [], []
            for r in tables["clm_pd"] + tables["clm_gd"]:
                if r.get("termination") not in ("completed", "target_error_reached"):
                    continue
                chi = min(max(r["chi_f"], 0.0), 1.0)
                phi = pf * chi ** pb + pnf * (1 - chi ** pb) + kprime(chi) * r["J"] ** e
                d_phi_m.append(abs(phi - r["phi"]))
                eta = dstfig.eta_model(fit, phi, chi)
                if eta > 0:
                    d_eta_m.append(abs(math.log(eta / r["eta"])))
            red = (clm.get("reduced_chi2") or {}).get("chi_f")
            w("Which stage misses: with each run's measured χ_f in place of the χ_f model, Eq. phi gives median "
              f"|Δφ| = {statistics.median(d_phi_m):.4f} and Eq. 4 then median |Δ ln η| = "
              f"{statistics.median(d_eta_m):.3f} ({len(d_eta_m)} runs), against "
              f"{statistics.median(c[2] for c in compared):.4f} and {statistics.median(c[0] for c in compared):.3f} "
              f"with it. The χ_f model (χ²_red = {red:.0f}, its errors scaled by √χ²_red) accounts for the "
              "difference; the rest is Eq. phi and the binary Eq. 4 themselves.\n")
    else:
        w("Not available: no prediction with bands for the CLM protocols (`dst make workflows/paper.yaml`).\n")


def state_variable_section(w, tables, fit):
    """Is chi_f the state variable Eq. 4 needs? The CLM runs of the state-variable
    family against the binary law at their chi_f and at the binary chi_f of equal
    chi_f_force, with the binary runs of the same family (another seed) as control."""
    w("## Which frictional fraction is the state variable? (`chi_f_force`)\n")
    clm, binary = flow_figures.state_variable_points(tables, fit)
    if not clm:
        w("Not available: needs the state-variable families (`dst make workflows/paper.yaml "
          "state_variable_binary state_variable_clm`, the seed-2 runs, about 2.5 CPU hours) and complete "
          "binary laws.\n")
        return

    sigma = dstfig.residual_sigma

    def summary(points, key):
        res = [p[key] for p in points]
        fin = [r for r in res if math.isfinite(r[0])]
        within = sum(abs(r[0]) <= 2 * sigma(r) for r in fin if math.isfinite(r[2]))
        counted = sum(math.isfinite(r[2]) for r in fin)
        return (f"median Δ ln η = {statistics.median(r[0] for r in fin):+.2f}, median |Δ ln η| = "
                f"{statistics.median(abs(r[0]) for r in fin):.2f}, {within} of {counted} within 2σ"
                + (f", {len(res) - len(fin)} past φc there" if len(res) > len(fin) else ""))

    def ratio(rows):
        # where the choice matters: near chi_f = 1 every fraction is 1
        vals = [r["chi_f_force"] / r["chi_f"] for r in rows
                if 0.02 < r["chi_f"] < 0.5 and math.isfinite(r["chi_f_force"])]
        return f"{statistics.median(vals):.2f} ({len(vals)} runs)" if vals else "no runs"

    b_rows, c_rows = tables["state_variable_binary"], tables["state_variable_clm"]
    w("Eq. 4 assumes that a CLM suspension with a fraction χ_f of frictional contacts flows like a binary "
      "mixture with the same χ_f. But the two choose their frictional contacts differently: in a binary mix "
      "they are the contacts between frictional disks, under the CLM the contacts whose normal force exceeds "
      "f_cl, i.e. the strongest. `chi_f_force` (docs/physics.md), the share of the contact normal force on "
      "frictional contacts, measures the difference. The seed-2 runs of paper_binary and paper_clm_pd "
      "record it (the seed-1 runs predate the column); they are tabled on their own as "
      f"`paper_state_variable_binary` ({len(b_rows)} runs) and `paper_state_variable_clm` ({len(c_rows)} runs). "
      f"Median chi_f_force / χ_f where 0.02 < χ_f < 0.5: binary {ratio(b_rows)}, CLM {ratio(c_rows)}.\n")
    w("Each CLM run is compared with the binary law (`fits/binary.json`) at its φ twice: at its χ_f, and at "
      "the χ_f of a binary mixture at the same J whose chi_f_force equals the run's (interpolated between "
      "the binary runs, `dstfig.equivalent_binary_chi`). σ combines the run's error and the laws' band "
      "(200 draws). The binary runs are the control: the law at their own χ_f (they are half of the "
      "data the law was fitted to, so this tests the fit, not a prediction).\n")
    w(f"- binary, at its χ_f: {summary(binary, 'count')};")
    w(f"- CLM at its χ_f: {summary(clm, 'count')};")
    w(f"- CLM at the binary χ_f of equal chi_f_force: {summary(clm, 'force')}.\n")
    bins = ((0.0, 0.3), (0.3, 0.7), (0.7, 1.01))
    w("| measured χ_f | CLM runs | median Δ ln η at χ_f | at equal chi_f_force |\n|---|---|---|---|")
    for lo, hi in bins:
        pts = [p for p in clm if lo <= p["row"]["chi_f"] < hi]
        med = lambda key: statistics.median(p[key][0] for p in pts)  # noqa: E731
        if pts:
            w(f"| {lo:.1f}–{min(hi, 1.0):.1f} | {len(pts)} | {med('count'):+.2f} | {med('force'):+.2f} |")
    w("\n`figures/paper/s8_state_variable` draws both. Positive: the CLM run is more viscous than the binary "
      "law says. Single seed per state point; the errors of χ_f and φ are single-run ones (see "
      "\"Are the error bars honest?\").\n")


def compressibility_section(w, R, tables, brief, claims):
    w("## Cusps and negative dynamic compressibility\n")
    w("From the data. Along a constant f_cl/(γ̇η0 d) series γ̇ and f_cl are fixed and P "
      f"grows as J falls. The paper finds, for f_cl/(γ̇η0 d) ≳ {paper.NEGATIVE_COMPRESSIBILITY_FCL_GD:g}, φ *falling* while P rises "
      "(a negative dynamic compressibility, which draws a cusp in η(φ)). For constant "
      "f_cl/(P d) it finds η and φ both monotonic. A step counts as significant when "
      "|Δφ| > 2 σ (σ combining both runs' errors).\n")
    falling = {}  # protocol label -> (values with a significant fall, values without, agrees with the paper)
    series = {}  # (prediction file, curve value) -> (the data fall?, lowest J, highest J)
    for name, col, label in (("clm_gd", "fcl_gd", "f_cl/(γ̇η0 d)"), ("clm_pd", "fcl", "f_cl/(P d)")):
        rows = tables[name]
        if not rows:
            w(f"- paper_{name}: no data yet.")
            continue
        falling[label] = ([], [], [])
        for value, g in dstfig.groups(rows, col).items():
            g = sorted(g, key=lambda r: -r["J"])  # J falling: P rising at fixed gammadot
            falls = []
            for a, b in zip(g, g[1:]):
                dphi = b["phi"] - a["phi"]
                sig = math.hypot(a["phi_err"], b["phi_err"])
                if dphi < -2 * sig:
                    falls.append(f"J {a['J']:.2g}→{b['J']:.2g}: φ {a['phi']:.4f}→{b['phi']:.4f}")
            phis = [r["phi"] for r in g]
            series[(f"const_{'fcl_gd' if name == 'clm_gd' else 'fcl_pd'}", value)] = (bool(falls), g[-1]["J"], g[0]["J"])
            falling[label][0 if falls else 1].append(f"{value:g}")
            # the paper: falls (cusps) for f_cl/(gammadot eta0 d) >~ 300, none at constant f_cl/(P d)
            expected = name == "clm_gd" and value >= paper.NEGATIVE_COMPRESSIBILITY_FCL_GD * (1 - 1e-9)
            falling[label][2].append(bool(falls) == expected)
            state = (f"φ falls as J falls at {len(falls)} step(s) ({'; '.join(falls)})"
                     if falls else "φ never falls significantly as J falls")
            w(f"- paper_{name}, {label} = {value:g} ({len(g)} runs, φ {min(phis):.3f}–{max(phis):.3f}): {state}")
    w("")
    along = prediction_falls_along_curves(R, series)
    if along:
        same = [key for key, (data_falls, _, _) in series.items() if key in along and along[key] == data_falls]
        other = [key for key in series if key in along and key not in same]
        w("The prediction of the same statement: along each curve in the (J, f_cl/(P d)) plane φ falls as J "
          "falls wherever `phi_falls_as_P_rises` is 1 in `predictions/const_fcl_*.csv` (the curve's own "
          "derivative, for either protocol: the state depends only on J and f_cl/(P d)). Within each data "
          f"series' J range the prediction and the data agree on whether φ falls in {len(same)} of "
          f"{len(same) + len(other)} series"
          + (" (not at " + ", ".join(f"{k[0][6:]} = {k[1]:g}: data {'fall' if series[k][0] else 'none'}, "
                                     f"prediction {'falls' if along[k] else 'none'}" for k in other) + ")"
             if other else "")
          + ". The table's last column is another derivative: dφ/d log P at fixed γ̇ *and fixed f_cl*, "
          "which crosses from one f_cl/(P d) curve to the next. Along a constant-f_cl/(γ̇η0 d) curve γ̇ and "
          "f_cl are fixed, so there the two coincide; along a constant-f_cl/(P d) curve f_cl moves with P, "
          "and a negative fixed-f_cl compressibility at its state points (the table's entries for "
          "`const_fcl_pd.csv.json`) does not make φ fall along it: the paper's \"monotonic at constant f_cl/(P d)\" and "
          "those entries are statements about different derivatives, and both hold.\n")
    if falling:
        agree = [a for _, _, flags in falling.values() for a in flags]
        claims.append((f"φ falls as P rises (negative dynamic compressibility, cusps) for f_cl/(γ̇η0 d) ≳ "
                       f"{paper.NEGATIVE_COMPRESSIBILITY_FCL_GD:g}, never at constant f_cl/(P d)",
                       "; ".join(f"constant {label}: at {', '.join(yes) or 'none'}" for label, (yes, _, _) in falling.items()),
                       "agrees" if all(agree) else "differs"))
        brief.append("**Negative dynamic compressibility** (φ falling as P rises, the paper's cusp; data): "
                     + "; ".join(f"constant {label}: at {', '.join(yes) or 'none'}"
                                 + (f" (not at {', '.join(no)})" if no else "")
                                 for label, (yes, no, _) in falling.items())
                     + f". The paper: for f_cl/(γ̇η0 d) ≳ {paper.NEGATIVE_COMPRESSIBILITY_FCL_GD:g}, and not at constant f_cl/(P d); "
                     + (f"{sum(sum(a) for _, _, a in falling.values())} of "
                        f"{sum(len(a) for _, _, a in falling.values())} series agree with that")
                     + (f"; the prediction says the same along {sum(along.get(k) == v[0] for k, v in series.items())} "
                        f"of {sum(k in along for k in series)} series (the table's fixed-f_cl compressibility "
                        "at constant f_cl/(P d) is a different derivative, see below)." if along else "."))
    side = sorted(glob.glob(os.path.join(R, "predictions", "*.csv.json")))
    if side:
        w("The same statements from the predictions of the CLM fit (`dst predict`; the fixed-γ̇ "
          "dynamic compressibility dφ/d log P < 0, and cusps where φ(J) turns back):\n")
        w("| prediction | curve | cusps (J) | negative compressibility at fixed γ̇ and f_cl (J range) |\n|---|---|---|---|")
        for path in side:
            s = json.load(open(path))
            for c in s.get("curves", []):
                param = next((f"{k} = {c[k]}" for k in ("fcl_pd", "fcl_gd", "alpha") if k in c), "")
                if "D" in c:
                    param += f", D = {c['D']}"
                cusps = ", ".join(f"{k['J']:.2g}" for k in c.get("cusps", []) if k.get("kind") == "phi_turning") or "none"
                neg = ", ".join(f"{r['J'][0]:.2g}–{r['J'][1]:.2g}" for r in c.get("negative_compressibility", [])) or "none"
                w(f"| `{os.path.relpath(path, R)}` | {param} | {cusps} | {neg} |")
        w("")
    else:
        w("Not available yet: the predictions need the CLM fit (`fits/clm.json`).\n")


def prediction_falls_along_curves(R, series):
    """For each (prediction, curve value) of `series`: does the predicted φ fall as J falls
    somewhere inside that data series' J range (phi_falls_as_P_rises = 1 at a valid
    point of the curve)? Series without a predicted curve are left out."""
    out = {}
    for pred in {key[0] for key in series}:
        rows = dstfig.read_csv(os.path.join(R, "predictions", pred + ".csv")) or []
        if not rows or "phi_falls_as_P_rises" not in rows[0]:
            continue
        param = next(iter(rows[0]))  # the first column names the curve
        for (p, value), (_, j_low, j_high) in series.items():
            if p != pred:
                continue
            curve = [r for r in rows if abs(r[param] - value) <= 1e-9 * abs(value) and r.get("valid", 1) == 1]
            if curve:
                out[(p, value)] = any(r["phi_falls_as_P_rises"] == 1 for r in curve
                                      if j_low * (1 - 1e-9) <= r["J"] <= j_high * (1 + 1e-9))
    return out


def contact_kn_of(records, family):
    """k_n of a family's runs, from their configurations (one value per family)."""
    values = {r["config"]["contact"]["kn"] for r in records if "paper_" + family in r["families"]}
    assert len(values) <= 1, f"paper_{family} mixes k_n values {values}"
    return values.pop() if values else None


def constant_phi_section(w, records, tables, brief, claims):
    w("## DST at constant φ\n")
    if tables["const_phi"]:
        w("η/η0 against rate = γ̇η0 d/f_cl (volume control, CLM). Runs that failed (listed "
          "under Families) are missing from these series.\n")
        kn_reference, kn_stiff = contact_kn_of(records, "const_phi"), contact_kn_of(records, "const_phi_stiff")
        series = (("const_phi", "const_phi_dense"), kn_reference), (("const_phi_stiff",), kn_stiff)
        series = [(names, kn) for names, kn in series if kn is not None]
        dst_jumps, dst_jump_values = [], []
        for names, kn_value in series:
            kn = f"k_n = {kn_value:g} f_cl/d"
            rows = [r for n in names for r in tables[n]]
            for phi, g in sorted(dstfig.groups(rows, "phi_target").items()):
                g = sorted(g, key=lambda r: r["rate"])
                jumps = [g[i + 1]["eta"] / g[i]["eta"] for i in range(len(g) - 1)]
                # the stiffness relative to the stress it carries (the paper keeps k_n/P ~ 2000)
                soft = min(kn_value / r["pressure"] for r in g if r["pressure"] > 0)
                rates = f"rate {g[0]['rate']:.3g}–{g[-1]['rate']:.3g}, smallest k_n/P {soft:.0f}"
                if jumps and kn_value == kn_reference:
                    dst_jumps.append(f"×{max(jumps):.1f} at φ = {phi:g}")
                    dst_jump_values.append(max(jumps))
                w(f"- φ = {phi:g} ({kn}, {len(g)} runs, {rates}): η/η0 from {g[0]['eta']:.3g} to "
                  f"{g[-1]['eta']:.3g}; largest jump between neighbouring rates ×{max(jumps):.2f}"
                  if jumps else f"- φ = {phi:g} ({kn}): one rate, η/η0 = {g[0]['eta']:.3g}")
        if dst_jumps:
            grows = all(a < b for a, b in zip(dst_jump_values, dst_jump_values[1:]))
            claims.append(("At constant φ, η jumps with the rate (DST), more the denser the suspension",
                           f"largest jumps {', '.join(dst_jumps)} (k_n = {kn_reference:g} f_cl/d)",
                           "agrees" if grows else "differs"))
            brief.append(f"**DST at constant φ** (largest η jump between neighbouring rates, k_n = {kn_reference:g} f_cl/d): "
                         + ", ".join(dst_jumps) + ("; the jump grows with φ, as in the paper" if grows else
                                                   "; the jump does not grow steadily with φ (in the paper it does)")
                         + f". Where k_n/P falls far below the paper's {paper.KN_OVER_P:g}, part of the jump is softening "
                         "(each series' smallest k_n/P is under DST at constant φ).")
        # The same (phi, rate) at both stiffnesses: how far k_n/P moves eta.
        soft = {(round(r["phi_target"], 6), round(r["rate"], 9)): r for r in tables["const_phi"] + tables["const_phi_dense"]}
        for r in tables["const_phi_stiff"]:
            s_ = soft.get((round(r["phi_target"], 6), round(r["rate"], 9)))
            if s_:
                w(f"\nAt φ = {r['phi_target']:g}, rate {r['rate']:.3g} both stiffnesses ran: η/η0 = {s_['eta']:.3g} ± "
                  f"{s_['eta_err']:.2g} at k_n/P = {kn_reference / s_['pressure']:.0f} and {r['eta']:.3g} ± "
                  f"{r['eta_err']:.2g} at k_n/P = {kn_stiff / r['pressure']:.0f} (φ measured {s_['phi']:.4f} and "
                  f"{r['phi']:.4f}). Near jamming η depends on the stiffness relative to the stress, so "
                  "volume-controlled series at high rate need k_n scaled to the stress they reach (the paper keeps "
                  f"k_n/P ≈ {paper.KN_OVER_P:g}); the jump read off the k_n = {kn_reference:g} series at "
                  f"φ = {r['phi_target']:g} mixes DST with softening.")
        w("")
    else:
        w("Not run yet (lowest priority of this session's compute).\n")
