"""The report's sections on the binary fit (paper Eqs. 2-4): the fitted laws and groups, the b
exponents against the paper's by its own estimator, the J <= 0.01 variant and whether m depends
on chi_f at all. Each section writes its lines with w() and adds its one-line verdict to brief
and its claim row to claims."""
import json
import math
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "figures"))
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "python"))
import dstfig  # noqa: E402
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
