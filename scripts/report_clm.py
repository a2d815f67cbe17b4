"""The report's sections on the CLM runs: against the binary law at their measured chi_f
(Eq. 4), the LF_DEM cap against the paper's, against the full prediction of `dst predict`, and
which frictional fraction is the state variable. Each section writes its lines with w() and adds
its one-line verdict to brief and its claim row to claims."""
import math
import os
import statistics
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "figures"))
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "python"))
import dstfig  # noqa: E402
import flow_figures  # noqa: E402  (the state-variable comparison, shared with figure s8)
from dst_results import paper  # noqa: E402
from report_common import table_run_ids  # noqa: E402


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


def clm_shifted_section(w, R, records, fit, brief):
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
    def versions(rs):
        v = sorted({r.get("physics_version") for r in rs})
        return "physics version " + (" and ".join(str(x) for x in v) if v else "?")
    partners = [clm[state_point(r)] for r in shifted if state_point(r) in clm]
    # The runs the binary table (and so its fit) holds: one id per row, seeds alike.
    binary_ids = set(table_run_ids(os.path.join(R, "paper_binary", "table.csv")))
    binary = [r for r in records if r.get("id") in binary_ids]
    w(f"Each clm_shifted run ({versions(shifted)}) beside the paper_clm_pd run of the same state point and "
      f"seed ({versions(partners)}). ln(η/η_Eq.4) is the excess over the binary law at the run's "
      f"measured φ and χ_f (the binary fit of `fits/binary.json`, from paper_binary runs of {versions(binary)}: "
      "the two columns share that law, so their difference is the cap's).")
    if residuals:
        med_a = statistics.median(x for x, _ in residuals)
        med_b = statistics.median(y for _, y in residuals)
        removed = 1 - med_a / med_b if med_b else float("nan")
        closes = ("closes the gap" if abs(med_a) < 0.05 else
                  "narrows the gap but does not close it: the CLM with either cap stays more viscous than the "
                  "binary law at its χ_f")
        w(f" Over the {len(residuals)} pairs the median excess is {med_a:+.3f} with the LF_DEM cap against "
          f"{med_b:+.3f} with the paper's: the cap removes {100 * removed:.0f} % of it, so it {closes}.")
        closer = "the LF_DEM cap" if abs(med_a) < abs(med_b) else "the paper's cap μ f_n"
        w(f" **Which reading is closest to the paper's figures** (Fig. 2 puts the CLM runs on the binary law): of "
          f"the two caps run here, {closer}, over the same {len(residuals)} state points; "
          + ("neither puts the CLM runs on the binary law.\n" if min(abs(med_a), abs(med_b)) >= 0.05 else
             "it puts them on the binary law within 0.05 in ln η.\n"))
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
