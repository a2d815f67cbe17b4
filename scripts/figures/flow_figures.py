"""The paper's figures (Dong & Trulsson, arXiv 1701.06934) from a dst results folder.

    python3 scripts/figures/flow_figures.py --results results --output results/figures/paper --prefix paper_

Families are found as RESULTS/<prefix><name>/table.csv with name in binary,
clm_pd, clm_gd, const_phi, references, d_family, state_variable_binary and
state_variable_clm; fits as RESULTS/fits/*.json;
predictions as RESULTS/predictions/*.csv. A figure whose inputs are missing is
skipped and listed in manifest.json (never drawn from made-up data).
"""
import argparse
import glob
import math
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import dstfig  # noqa: E402
from dstfig import plt  # noqa: E402


groups = dstfig.groups


def errorbar(ax, rows, x, y, **kw):
    rows = sorted(rows, key=lambda r: r[x])
    xs = [r[x] for r in rows]
    ys = [r[y] for r in rows]
    xe = [r.get(x + "_err", 0) or 0 for r in rows]
    ye = [r.get(y + "_err", 0) or 0 for r in rows]
    kw.setdefault("fmt", "o")
    kw.setdefault("mfc", "none")
    return ax.errorbar(xs, ys, xerr=xe, yerr=ye, **kw)


def colors(n):
    cmap = plt.get_cmap("viridis")
    return [cmap(i / max(1, n - 1)) for i in range(n)]


def fig_binary(w, tables, fit, fit_path):
    rows = tables.get("binary", [])
    if not rows:
        return w.skip("fig1_eta_phi_binary", "no binary table")
    fig, ax = plt.subplots()
    gs = groups(rows, "frictional_fraction")
    for color, (nf, g) in zip(colors(len(gs)), gs.items()):
        chi = float(np.mean([r["chi_f"] for r in g]))
        errorbar(ax, g, "phi", "eta", color=color, label=f"$N_f$={nf:g}, $\\chi_f$={chi:.2f}")
        lo = min(r["phi"] for r in g) - 0.02
        if dstfig.laws_complete(fit):
            phic = dstfig.law(fit, "phic")(chi)
            phis = np.linspace(lo, phic - 1e-3, 200)
            ax.plot(phis, [dstfig.eta_model(fit, p, chi) for p in phis], "--", color=color, lw=0.8)
        elif fit:
            # no determined combination law: draw this group's own Eq. 2 fit instead
            gf = next((x for x in fit.get("groups", []) if x.get("determined") and float(x["group"]) == float(nf)), None)
            if gf:
                phic, k, m = gf["phic"]["value"], gf["k"]["value"], gf["m"]["value"]
                phis = np.linspace(lo, phic - 1e-3, 200)
                ax.plot(phis, [k * (phic - p) ** (-m) for p in phis], ":", color=color, lw=0.8)
    ax.set_yscale("log")
    etas = [r["eta"] for r in rows if r["eta"] > 0]
    ax.set_ylim(min(etas) / 2, max(etas) * 5)  # the fitted curves diverge at phic
    ax.set_xlabel(r"$\phi$")
    ax.set_ylabel(r"$\eta/\eta_0$")
    ax.legend(frameon=False)
    if fit and fit.get("determined"):
        title = "binary mixtures (dashed: Eq. 4 fit)"
    elif dstfig.laws_complete(fit):
        title = f"binary (dashed: Eq. 4; {dstfig.law_forms(fit)})"
    elif fit:
        title = "binary (dotted: Eq. 2 per group; no combination fit)"
    else:
        title = "binary mixtures"
    # The markers are the table's rows (replica means); where no bar shows, it is smaller than the symbol.
    ax.set_title(title + "\nbars: 1σ (hidden if smaller than markers)", fontsize=7)
    w.save(fig, "fig1_eta_phi_binary", [tables["_paths"]["binary"]] + ([fit_path] if fit else []))


def fig_clm(w, tables, fit, fit_path, name, key, label, prediction_path=None):
    rows = tables.get(name, [])
    if not rows:
        return w.skip(f"fig2_eta_phi_{name}", f"no {name} table")
    fig, ax = plt.subplots()
    gs = groups(rows, key)
    # the full prediction of this protocol (dst predict: chi_f, phi and eta from the fits)
    predicted = dstfig.read_csv(prediction_path) if prediction_path else []
    param = next(iter(predicted[0])) if predicted else None
    for color, (v, g) in zip(colors(len(gs)), gs.items()):
        errorbar(ax, g, "phi", "eta", color=color, label=f"{label}={v:g}")
        if dstfig.laws_complete(fit):
            # the binary fit's Eq. 4 evaluated at each run's measured phi and chi_f
            g = sorted(g, key=lambda r: r["J"])
            ax.plot([r["phi"] for r in g], [dstfig.eta_model(fit, r["phi"], r["chi_f"]) for r in g],
                    "--", color=color, lw=0.8)
        curve = [c for c in predicted if abs(c[param] - v) <= 1e-9 * abs(v) and c["valid"] == 1
                 and min(r["J"] for r in g) <= c["J"] <= max(r["J"] for r in g)]
        if curve:
            ax.plot([c["phi"] for c in curve], [c["eta"] for c in curve], "-", color=color, lw=0.6, alpha=0.8)
    ax.set_yscale("log")
    ax.set_xlabel(r"$\phi$")
    ax.set_ylabel(r"$\eta/\eta_0$")
    ax.legend(frameon=False)
    # One key per line: on one line the title ran past the axes and was cut off.
    lines = [f"CLM, constant {label}", r"dashed: binary-fit Eq. 4 at the measured $\phi$, $\chi_f$"]
    if fit and not fit.get("determined"):
        lines.append(dstfig.law_forms(fit))
    if predicted:
        lines.append(r"solid: dst predict ($\chi_f$, $\phi$ and $\eta$ from the fits)")
    ax.set_title("\n".join(lines), fontsize=7)
    w.save(fig, f"fig2_eta_phi_{name}", [tables["_paths"][name]] + ([fit_path] if fit else [])
           + ([prediction_path] if predicted else []))


def fig_clm_residual(w, tables, fit, fit_path):
    """ln(eta / Eq. 4) of every CLM run against its chi_f: does the binary law
    collapse the CLM data, as the paper finds? Error bars: the run's eta error with
    its phi error propagated through Eq. 4; the shaded band: the fitted laws'
    one-sigma spread (draws from laws.covariance) at the run's phi and chi_f."""
    rows = [("clm_pd", r) for r in tables.get("clm_pd", [])] + [("clm_gd", r) for r in tables.get("clm_gd", [])]
    if not rows or not dstfig.laws_complete(fit):
        return w.skip("s7_clm_vs_binary_law", "needs the CLM tables and complete binary laws")
    draws = dstfig.drawn_laws(fit)
    fig, ax = plt.subplots()
    styles = {"clm_pd": ("o", "C0", r"constant $f_{cl}/(Pd)$"), "clm_gd": ("s", "C3", r"constant $f_{cl}/(\dot\gamma\eta_0 d)$")}
    for name, (marker, color, label) in styles.items():
        pts = []
        for n, r in rows:
            if n != name:
                continue
            res, run_sigma, band = dstfig.eq4_residual(fit, draws, r, r["chi_f"])
            if math.isfinite(res):
                pts.append((r["chi_f"], res, run_sigma, band))
        if not pts:
            continue
        pts.sort()
        ax.errorbar([p[0] for p in pts], [p[1] for p in pts], yerr=[p[2] for p in pts], fmt=marker, mfc="none",
                    color=color, label=label, ms=3)
        if draws:
            ax.errorbar([p[0] for p in pts], [p[1] for p in pts], yerr=[min(p[3], 5.0) for p in pts], fmt="none",
                        ecolor=color, alpha=0.25, elinewidth=4)
    ax.axhline(0, color="k", lw=0.6)
    ax.set_xlabel(r"$\chi_f$")
    ax.set_ylabel(r"$\ln(\eta / \eta_{\mathrm{Eq.\,4}})$ at the measured $\phi$, $\chi_f$")
    ax.legend(frameon=False)
    ax.set_title("CLM runs against the binary law at their measured $\\chi_f$\n"
                 "(bars: run error; shade: the laws' 1σ)", fontsize=7)
    w.save(fig, "s7_clm_vs_binary_law", [tables["_paths"]["clm_pd"], tables["_paths"]["clm_gd"], fit_path])


def fig_clm_excess(w, tables, fit, fit_path):
    """The CLM excess over the binary law in the two forms a log eta-phi plot hides
    (issue 20): left, delta phi = phi_run - phi_law(eta_run, chi_f), the shift at equal
    eta and chi_f (dstfig.clm_excess_at_equal_eta); right, delta mu = mu_run -
    mu_binary(J, chi_f), the binary runs at the same J interpolated in chi_f."""
    clm = [("clm_pd", r) for r in tables.get("clm_pd", [])] + [("clm_gd", r) for r in tables.get("clm_gd", [])]
    if not clm or not dstfig.laws_complete(fit) or not tables.get("binary"):
        return w.skip("s9_clm_excess", "needs the CLM and binary tables and complete binary laws")
    fig, (left, right) = plt.subplots(1, 2, figsize=(6.8, 2.7))
    styles = {"clm_pd": ("o", "C0", r"constant $f_{cl}/(Pd)$"), "clm_gd": ("s", "C3", r"constant $f_{cl}/(\dot\gamma\eta_0 d)$")}
    for name, (marker, color, label) in styles.items():
        rows = [r for n, r in clm if n == name]
        dphi = [(r["chi_f"], *dstfig.clm_excess_at_equal_eta(fit, r)) for r in rows]
        dphi = [p for p in dphi if math.isfinite(p[1])]
        if dphi:
            left.errorbar([p[0] for p in dphi], [p[1] for p in dphi], yerr=[p[2] for p in dphi], fmt=marker,
                          mfc="none", color=color, label=label, ms=3)
        dmu = []
        for r in rows:
            mu_bin, mu_bin_err = dstfig.binary_mu_at(tables["binary"], r["J"], r["chi_f"])
            if math.isfinite(mu_bin):
                dmu.append((r["J"], r["mu"] - mu_bin, math.hypot(r["mu_err"], mu_bin_err)))
        if dmu:
            right.errorbar([p[0] for p in dmu], [p[1] for p in dmu], yerr=[p[2] for p in dmu], fmt=marker,
                           mfc="none", color=color, label=label, ms=3)
    for ax in (left, right):
        ax.axhline(0, color="k", lw=0.6)
    left.set_xlabel(r"$\chi_f$")
    left.set_ylabel(r"$\Delta\phi$ at equal $\eta$, $\chi_f$")
    left.set_title(r"$\phi - \phi_{\mathrm{law}}$, $\eta = k(\chi)(\phi_c(\chi)-\phi_{\mathrm{law}})^{-m(\chi)}$",
                   fontsize=7)
    right.set_xscale("log")
    right.set_xlabel(r"$J$")
    right.set_ylabel(r"$\Delta\mu$ at equal $J$, $\chi_f$")
    right.set_title(r"$\mu - \mu_{\mathrm{binary}}(J, \chi_f)$ (binary runs, linear in $\chi_f$)", fontsize=7)
    left.legend(frameon=False)
    w.save(fig, "s9_clm_excess", [tables["_paths"]["clm_pd"], tables["_paths"]["clm_gd"],
                                  tables["_paths"]["binary"], fit_path])


def state_variable_points(tables, fit):
    """The state-variable comparison of the report and figure s8: for every CLM run
    of the state-variable family, ln(eta / Eq. 4) at its measured chi_f and at the
    binary chi_f of equal chi_f_force (dstfig.equivalent_binary_chi), and for every
    binary run of that family (seed 2, half of what the binary law was fitted to)
    the same at its chi_f, the check of the fit. Returns (clm, binary) lists of dicts; empty without the tables, a
    complete binary law or any chi_f_force."""
    binary = tables.get("state_variable_binary", [])
    clm = tables.get("state_variable_clm", [])
    if not binary or not clm or not dstfig.laws_complete(fit):
        return [], []
    draws = dstfig.drawn_laws(fit)
    out_clm, out_binary = [], []
    for r in clm:
        chi_eq = dstfig.equivalent_binary_chi(binary, r["J"], r["chi_f_force"])
        if not math.isfinite(chi_eq):
            continue
        count = dstfig.eq4_residual(fit, draws, r, r["chi_f"])
        force = dstfig.eq4_residual(fit, draws, r, chi_eq)
        out_clm.append({"row": r, "chi_eq": chi_eq, "count": count, "force": force})
    for r in binary:
        out_binary.append({"row": r, "count": dstfig.eq4_residual(fit, draws, r, r["chi_f"])})
    return out_clm, out_binary


def fig_state_variable(w, tables, fit, fit_path):
    """(a) chi_f_force against chi_f: the frictional contacts' share of the normal
    force, binary (a random subset of contacts) and CLM (the strongest ones).
    (b) ln(eta / Eq. 4) of the CLM runs at the measured chi_f (open) and at the binary
    chi_f of equal chi_f_force (filled), with the binary seed-2 runs at their chi_f
    for reference. Bars: run and laws' one sigma combined; points beyond ±2.5 are
    arrows at the edge."""
    clm, binary = state_variable_points(tables, fit)
    if not clm:
        return w.skip("s8_state_variable", "needs the state-variable tables with chi_f_force and complete binary laws")
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(6.8, 2.8))
    b_rows = tables["state_variable_binary"]
    for color, (J, g) in zip(colors(len(groups(b_rows, "J"))), groups(b_rows, "J").items()):
        errorbar(ax, g, "chi_f", "chi_f_force", color=color, fmt="s-", lw=0.5, label=f"binary, J={J:.2g}")
    for marker, (fcl, g) in zip("o^vDPX<>", groups(tables["state_variable_clm"], "fcl").items()):
        errorbar(ax, g, "chi_f", "chi_f_force", color="C3", fmt=marker, label=f"CLM, $f_{{cl}}/(Pd)$={fcl:g}")
    ax.plot([0, 1], [0, 1], "k:", lw=0.6)
    ax.set_xlabel(r"$\chi_f$ (frictional / all contacts)")
    ax.set_ylabel(r"$\chi_f^{\mathrm{force}}$ (their share of $\sum f_n$)")
    ax.legend(frameon=False, fontsize=5.5)

    sigma = dstfig.residual_sigma

    def finite(points, key):
        return [p for p in points if math.isfinite(p[key][0])]

    ctrl = finite(binary, "count")
    bx.errorbar([p["row"]["chi_f"] for p in ctrl], [p["count"][0] for p in ctrl],
                yerr=[min(sigma(p["count"]), 5.0) for p in ctrl], fmt="s", color="0.5", mfc="none", ms=3,
                label="binary (seed 2) at its $\chi_f$")
    for key, mfc, label in (("count", "none", "CLM at its $\chi_f$"),
                            ("force", "C3", "CLM at the binary $\chi_f$ of equal $\chi_f^{\mathrm{force}}$")):
        pts = finite(clm, key)
        bx.errorbar([p["row"]["chi_f"] for p in pts], [p[key][0] for p in pts],
                    yerr=[min(sigma(p[key]), 5.0) for p in pts], fmt="o", color="C3", mfc=mfc, ms=3, label=label)
    # A few runs nearest jamming lie far off (Eq. 4 diverges there); drawn at the
    # edge as arrows so they do not stretch the axis for all the others.
    limit = 2.5
    off = [(p["row"]["chi_f"], p[key][0]) for points, key in ((ctrl, "count"), (finite(clm, "count"), "count"),
                                                               (finite(clm, "force"), "force"))
           for p in points if abs(p[key][0]) > limit]
    if off:
        bx.set_ylim(-limit, limit)
        for x, y in off:
            bx.plot([x], [math.copysign(limit * 0.97, y)], marker="^" if y > 0 else "v", color="k", ms=3)
        bx.text(0.98, 0.02, f"{len(off)} beyond ±{limit:g} (arrows)", transform=bx.transAxes, ha="right",
                va="bottom", fontsize=5.5)
    bx.axhline(0, color="k", lw=0.6)
    bx.set_xlabel(r"measured $\chi_f$")
    bx.set_ylabel(r"$\ln(\eta/\eta_{\mathrm{Eq.\,4}})$ at the measured $\phi$")
    bx.legend(frameon=False, fontsize=5.5)
    fig.suptitle("Which frictional fraction is the state variable? (bars: run and laws' 1σ)", fontsize=7)
    w.save(fig, "s8_state_variable", [tables["_paths"]["state_variable_binary"],
                                      tables["_paths"]["state_variable_clm"], fit_path])


def fig_d_family(w, results, tables):
    paths = sorted(glob.glob(os.path.join(results, "predictions", "*d_family*.csv")))
    if not paths:
        return w.skip("fig3_d_family", "no d_family predictions")
    fig, ax = plt.subplots()
    bands = False
    # The paper_d_family runs on their predicted curves: one colour per alpha, the
    # same as the curve's (both sorted by alpha).
    runs = groups(tables.get("d_family", []), "alpha")
    run_colors = {}
    for path in paths:
        rows = dstfig.read_csv(path)
        by = groups(rows, "alpha") if rows and "alpha" in rows[0] else {"": rows}
        base = os.path.basename(path)
        for color, (a, g) in zip(colors(len(by)), by.items()):
            g = [r for r in g if r.get("valid", 1) == 1 and not math.isnan(r["eta"])]
            if not g:
                continue
            style = "-" if "limit" not in base else ":"
            lab = f"$\\alpha$={a:g}" if a != "" else base
            if "frictional" in base and "frictionless" not in base:
                lab, color, style = "D = 0 (frictional)", "k", ":"
            elif "frictionless" in base:
                lab, color, style = r"D = $\infty$ (frictionless)", "grey", ":"
            ax.plot([r["phi"] for r in g], [r["eta"] for r in g], style, color=color, label=lab, lw=1)
            if a != "" and "frictional" not in base:
                run_colors[a] = color
            # one-sigma band of eta at the predicted phi (dst predict's drawn models);
            # thin lines, as phi need not be monotonic along a curve
            if "eta_lo" in g[0]:
                for edge in ("eta_lo", "eta_hi"):
                    ax.plot([r["phi"] for r in g], [r[edge] if math.isfinite(r[edge]) else float("nan") for r in g],
                            "-", color=color, lw=0.4, alpha=0.5)
            bands = bands or "eta_lo" in g[0]
    drawn_runs = 0
    for a, g in runs.items():
        color = next((c for value, c in run_colors.items() if abs(value - a) <= 1e-9 * max(1.0, abs(a))), "k")
        errorbar(ax, sorted(g, key=lambda r: r["J"]), "phi", "eta", color=color, fmt="o", ms=2.5)
        drawn_runs += len(g)
    ax.set_yscale("log")
    ax.set_xlabel(r"$\phi$")
    ax.set_ylabel(r"$\eta/\eta_0$")
    ax.legend(frameon=False)
    lines = [r"D-family $f_{cl}/(Pd) = D\,(J/J_0)^{\alpha}$ (Eq. 6), $J_0$ = 0.001, D = 1",
             "lines: dst predict" + (r" (thin: 1$\sigma$ band of $\eta$)" if bands else "")]
    if drawn_runs:
        lines.append(f"points: the {drawn_runs} paper_d_family runs")
    ax.set_title("\n".join(lines), fontsize=7)
    w.save(fig, "fig3_d_family", paths + ([tables["_paths"]["d_family"]] if drawn_runs else []))


def fig_const_phi(w, tables):
    # phi = 0.76 at k_n = 2000 f_cl/d is its own family (paper_const_phi_dense)
    rows = tables.get("const_phi", []) + tables.get("const_phi_dense", [])
    if not rows:
        return w.skip("s1_eta_rate_const_phi", "no const_phi table")
    fig, ax = plt.subplots()
    gs = groups(rows, "phi_target")
    for color, (phi, g) in zip(colors(len(gs)), gs.items()):
        errorbar(ax, g, "rate", "eta", color=color, label=f"$\\phi$={phi:g}")
        g = sorted(g, key=lambda r: r["rate"])
        ax.plot([r["rate"] for r in g], [r["eta"] for r in g], "-", color=color, lw=0.6)
    stiff = tables.get("const_phi_stiff", [])
    for phi, g in groups(stiff, "phi_target").items():
        color = "k"
        errorbar(ax, g, "rate", "eta", color=color, label=f"$\\phi$={phi:g}, $k_n$=20000 $f_{{cl}}/d$", fmt="s")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel(r"$\dot\gamma\eta_0/(f_{cl} d)$")
    ax.set_ylabel(r"$\eta/\eta_0$")
    ax.legend(frameon=False)
    ax.set_title("constant volume: DST check", fontsize=7)
    w.save(fig, "s1_eta_rate_const_phi", [tables["_paths"][n] for n in ("const_phi", "const_phi_dense", "const_phi_stiff")
                                          if tables.get(n)])


def fig_coefficients(w, fit, fit_path):
    """k, phic and m of each N_f group against its chi_f, with the combination law the
    predictions use and, when that is the joint fit's, the two-stage law too."""
    if not fit or not fit.get("groups"):
        return w.skip("s2_k_phic_m_chi", "no binary fit")
    fig, axes = plt.subplots(1, 3, figsize=(7.0, 2.3))
    det = [g for g in fit["groups"] if g.get("determined")]
    chis = np.linspace(0, 1, 101)
    for ax, name, label in zip(axes, ("k", "phic", "m"), ("$k$", r"$\phi_c$", "$m$")):
        ax.errorbar([g["chi"]["value"] for g in det], [g[name]["value"] for g in det],
                    yerr=[g[name]["err"] for g in det], fmt="o", mfc="none", color="C0")
        entry = (fit.get("laws") or {}).get(name) or {}
        y = dstfig.law(fit, name)
        if y is not None and entry.get("form") == "interpolated":
            ax.plot(chis, [y(c) for c in chis], "-", color="C2", lw=0.8, label="interpolated (no $\\chi^b$ law)")
            ax.legend(frameon=False)
        elif y is not None:
            b = entry.get("b", dstfig.value(fit, "b_" + name))
            src = entry.get("source", fit.get("method", ""))
            ax.plot(chis, [y(c) for c in chis], "--", color="C1", label=f"b = {b:.2f} ({src.replace('_', '-')})")
            # The joint fit trades the groups' phic, k and m against each other; the
            # two-stage law is fitted to the points drawn here, so show both.
            stage = (fit.get("two_stage") or {}).get(name) or {}
            if src == "joint" and stage.get("determined"):
                two = dstfig.law_from_entry({"form": "combination", "frictional": stage["frictional"]["value"],
                                             "frictionless": stage["frictionless"]["value"],
                                             "b": stage["b"]["value"]})
                ax.plot(chis, [two(c) for c in chis], ":", color="C3",
                        label=f"b = {stage['b']['value']:.2f} (two-stage)")
            ax.legend(frameon=False)
        ax.set_xlabel(r"$\chi_f$")
        ax.set_ylabel(label)
    w.save(fig, "s2_k_phic_m_chi", [fit_path])


def fig_vs_J(w, tables, clm_fit, clm_fit_path, quantity, ylabel, name):
    have = [n for n in ("clm_pd", "clm_gd") if tables.get(n)]
    if not have:
        return w.skip(name, "no CLM tables")
    fig, axes = plt.subplots(1, len(have), figsize=(3.4 * len(have), 2.6), squeeze=False)
    for ax, fam in zip(axes[0], have):
        key, label = ("fcl", r"$f_{cl}/(Pd)$") if fam == "clm_pd" else ("fcl_gd", r"$f_{cl}/(\dot\gamma\eta_0 d)$")
        gs = groups(tables[fam], key)
        for color, (v, g) in zip(colors(len(gs)), gs.items()):
            errorbar(ax, g, "J", quantity, color=color, label=f"{v:g}")
            if quantity == "chi_f" and clm_fit:
                Js = np.logspace(math.log10(min(r["J"] for r in g)), math.log10(max(r["J"] for r in g)), 100)
                fcl = (lambda J: v) if fam == "clm_pd" else (lambda J: v * J)
                curve = [dstfig.chi_model(clm_fit, fcl(J), J) for J in Js]
                if None not in curve:
                    ax.plot(Js, curve, "--", color=color, lw=0.8)
        ax.set_xscale("log")
        ax.set_xlabel("$J$")
        ax.set_ylabel(ylabel)
        ax.legend(frameon=False, title=label, title_fontsize=6)
    inputs = [tables["_paths"][f] for f in have] + ([clm_fit_path] if clm_fit and quantity == "chi_f" else [])
    w.save(fig, name, inputs)


def snapshot_figure(w, results, prefix):
    """CLM and binary snapshots (supplement): wall disks red, disks without frictional
    contacts white, others blue shaded by their number of frictional contacts."""
    import h5py
    picks = []
    for fam, title in (("clm_pd", "CLM"), ("binary", "binary")):
        rows = dstfig.read_table(os.path.join(results, prefix + fam, "table.csv"))
        # the state closest to the paper's chi_f ~ 0.12
        rows = [r for r in rows if 0 < r["chi_f"] < 0.5]
        if not rows:
            continue
        best = min(rows, key=lambda r: abs(r["chi_f"] - 0.12))
        h5 = os.path.join(results, "runs", best["run_id"], "run.h5")
        if os.path.exists(h5):
            picks.append((title, best, h5))
    if len(picks) < 1:
        return w.skip("s6_snapshots", "no run.h5 with 0 < chi_f < 0.5 (trajectories are not committed)")
    fig, axes = plt.subplots(len(picks), 1, figsize=(7.0, 2.0 * len(picks)), squeeze=False)
    for ax, (title, row, h5) in zip(axes[:, 0], picks):
        with h5py.File(h5, "r") as f:
            pos = f["particles/all/position/value"][-1]
            fc = f["particles/all/frictional_contacts/value"][-1]
            d = f["particles/all/diameter"][:]
            wpos = f["particles/walls/position/value"][-1]
            wd = f["particles/walls/diameter"][:]
        from matplotlib.collections import PatchCollection
        from matplotlib.patches import Circle
        top = max(1, fc.max())
        cmap = plt.get_cmap("Blues")
        patches, face = [], []
        for (x, y), dd, n in zip(pos, d, fc):
            patches.append(Circle((x, y), dd / 2))
            face.append("white" if n == 0 else cmap(0.3 + 0.7 * n / top))
        ax.add_collection(PatchCollection(patches, facecolor=face, edgecolor="k", linewidth=0.2))
        ax.add_collection(PatchCollection([Circle((x, y), dd / 2) for (x, y), dd in zip(wpos, wd)],
                                          facecolor="red", edgecolor="k", linewidth=0.2))
        ax.set_xlim(0, max(wpos[:, 0].max(), pos[:, 0].max()))
        ax.set_ylim(wpos[:, 1].min() - 1, wpos[:, 1].max() + 1)
        ax.set_aspect("equal")
        ax.set_axis_off()
        ax.set_title(f"{title}: $\\chi_f$ = {row['chi_f']:.2f}, $\\eta/\\eta_0$ = {row['eta']:.3g}, "
                     f"J = {row['J']:.2g}", fontsize=7)
    w.save(fig, "s6_snapshots", [p[2] for p in picks])


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--results", required=True)
    ap.add_argument("--output", required=True)
    ap.add_argument("--input", action="append", default=[], help="(recorded by dst make; not needed)")
    ap.add_argument("--prefix", default="paper_")
    args = ap.parse_args()
    w = dstfig.FigureWriter(args.output)
    tables = {"_paths": {}}
    for name in ("binary", "clm_pd", "clm_gd", "const_phi", "const_phi_dense", "const_phi_stiff", "references",
                 "d_family", "state_variable_binary", "state_variable_clm"):
        path = os.path.join(args.results, args.prefix + name, "table.csv")
        tables[name] = dstfig.read_table(path)
        tables["_paths"][name] = path
    fit_path = os.path.join(args.results, "fits", args.prefix.rstrip("_") + "_binary.json")
    if not os.path.exists(fit_path):
        fit_path = os.path.join(args.results, "fits", "binary.json")
    fit = dstfig.read_json(fit_path)
    clm_path = os.path.join(args.results, "fits", args.prefix.rstrip("_") + "_clm.json")
    if not os.path.exists(clm_path):
        clm_path = os.path.join(args.results, "fits", "clm.json")
    clm_fit = dstfig.read_json(clm_path)

    fig_binary(w, tables, fit, fit_path)
    predictions = os.path.join(args.results, "predictions")
    fig_clm(w, tables, fit, fit_path, "clm_pd", "fcl", r"$f_{cl}/(Pd)$", os.path.join(predictions, "const_fcl_pd.csv"))
    fig_clm(w, tables, fit, fit_path, "clm_gd", "fcl_gd", r"$f_{cl}/(\dot\gamma\eta_0 d)$",
            os.path.join(predictions, "const_fcl_gd.csv"))
    fig_d_family(w, args.results, tables)
    fig_clm_residual(w, tables, fit, fit_path)
    fig_clm_excess(w, tables, fit, fit_path)
    fig_state_variable(w, tables, fit, fit_path)
    fig_const_phi(w, tables)
    fig_coefficients(w, fit, fit_path)
    fig_vs_J(w, tables, clm_fit, clm_path, "chi_f", r"$\chi_f$", "s3_chi_J")
    fig_vs_J(w, tables, clm_fit, clm_path, "phi", r"$\phi$", "s4_phi_J")
    fig_vs_J(w, tables, clm_fit, clm_path, "mu", r"$\mu$", "s5_mu_J")
    snapshot_figure(w, args.results, args.prefix)
    w.finish()


if __name__ == "__main__":
    main()
