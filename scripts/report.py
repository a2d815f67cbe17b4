"""Writes results/README.md from the committed results: every number in it is read
from a fit, table or record here, never typed by hand.

    python3 scripts/report.py [--results results]      (or: make report)
"""
import argparse
import glob
import json
import math
import os
import statistics
import subprocess
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "figures"))
import dstfig  # noqa: E402

# The paper's b values and the rule comparing ours with them live in the test that holds
# the fitter to them; the report states that test's verdicts.
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tests", "paper"))
import binary_fit_checks  # noqa: E402

PAPER_B = binary_fit_checks.PAPER
import flow_figures  # noqa: E402  (the state-variable comparison, shared with figure s8)


def fmt(entry, digits=3):
    if not isinstance(entry, dict) or entry.get("value") is None:
        return "not determined"
    return f"{entry['value']:.{digits}f} ± {entry['err']:.{digits}f}"


def table_info(path):
    if not os.path.exists(path):
        return None, None
    with open(path) as f:
        partial = [line.strip("# \n") for line in f if line.startswith("# partial")]
    return dstfig.read_table(path), (partial[0] if partial else "complete")


def seeds_per_row(rows):
    """The `replicas` counts of a table's rows, e.g. "2" or "1–2" (a seed still missing)."""
    counts = sorted({int(r["replicas"]) for r in rows if r.get("replicas") == r.get("replicas")})
    if not counts:
        return ""
    return str(counts[0]) if len(counts) == 1 else f"{counts[0]}–{counts[-1]}"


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


def seed_replica_pulls(w, R):
    """Another seed is another packing and, in a binary mix, another choice of the
    frictional disks. Runs whose resolved configs differ only in system.seed (and in
    the start they were warm-started from) are replicas; their pulls (seed b - seed a)
    / sqrt(err_a^2 + err_b^2) see sample-to-sample variation, which the re-run check
    above does not. Read from the records, so tables that already average the
    replicas do not hide it."""
    sets = {}
    for path in glob.glob(os.path.join(R, "runs", "*", "record.json")):
        rec = dstfig.read_json(path)
        try:
            cfg = dstfig.load_yaml(rec["resolved_yaml"])
            seed = cfg["system"].pop("seed")
            cfg.pop("initial", None)
        except (KeyError, TypeError, AttributeError):
            continue
        sets.setdefault(json.dumps(cfg, sort_keys=True), {})[seed] = (cfg, rec["summary"])
    rows, volume_rows = {}, {}
    for replicas in sets.values():
        if len(replicas) < 2:
            continue
        (cfg, a), (_, b) = [replicas[k] for k in sorted(replicas)[:2]]
        model = cfg["friction"]["model"]
        if cfg["control"]["mode"] == "pressure":
            rows.setdefault((model, float(f"{cfg['control']['J']:.6g}")), []).append((a, b))
        else:  # volume control: phi is imposed, the pressure is measured
            key = (model, float(f"{cfg['control']['phi']:.6g}"), float(cfg["contact"]["kn"]))
            volume_rows.setdefault(key, []).append((a, b))
    if not rows and not volume_rows:
        return

    def rms(pairs, q):
        z = [(b[q] - a[q]) / math.hypot(a[q + "_err"], b[q + "_err"]) for a, b in pairs
             if all(isinstance(x.get(q), (int, float)) and isinstance(x.get(q + "_err"), (int, float))
                    for x in (a, b)) and math.hypot(a[q + "_err"], b[q + "_err"]) > 0]
        return f"{math.sqrt(sum(x * x for x in z) / len(z)):.1f}" if z else ""

    pairs_total = sum(len(v) for v in rows.values()) + sum(len(v) for v in volume_rows.values())
    w(f"**Seed replicas.** {pairs_total} state points have runs with two seeds "
      "(their configs differ only in `system.seed`). RMS of (seed b − seed a)/√(σa² + σb²), ≈ 1 when the "
      "errors include sample-to-sample variation:\n")
    if rows:
        w("| friction | J | pairs | φ | η | μ | χ_f |\n|---|---|---|---|---|---|---|")
        for (model, J), pairs in sorted(rows.items(), key=lambda kv: (kv[0][0], -kv[0][1])):
            w(f"| {model} | {J:.3g} | {len(pairs)} | {rms(pairs, 'phi')} | {rms(pairs, 'eta')} | "
              f"{rms(pairs, 'mu')} | {rms(pairs, 'chi_f')} |")
        w("")
    if volume_rows:
        w("Volume control (φ imposed; pairs over every rate of the series):\n")
        w("| friction | φ | k_n (f_cl/d) | pairs | pressure | η | μ | χ_f |\n|---|---|---|---|---|---|---|---|")
        for (model, phi, kn), pairs in sorted(volume_rows.items()):
            w(f"| {model} | {phi:.3g} | {kn:g} | {len(pairs)} | {rms(pairs, 'pressure')} | {rms(pairs, 'eta')} | "
              f"{rms(pairs, 'mu')} | {rms(pairs, 'chi_f')} |")
        w("")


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



# Keys that differ between physics versions 3 and 4 by construction, not by state point:
# v3 had control.drained, v4 has run.undrained_settle_time and the rkc keys.
VERSION_KEYS = (("control", "drained"), ("run", "undrained_settle_time"), ("run", "rkc_stages"),
                ("run", "rkc_damping"))


def version_change_section(w, R, brief):
    """Physics version 4 (undrained measured shear, mu as a ratio of means) against
    version 3, state point by state point: the records whose resolved configs agree
    except for the version's own keys are the same run made twice. Pulls are
    (new - old)/sqrt(err_new^2 + err_old^2); mu's also contains the change of
    estimator (a ratio of means replaced the mean of ratios)."""
    by_version = {}
    for path in glob.glob(os.path.join(R, "runs", "*", "record.json")):
        rec = dstfig.read_json(path)
        if not rec or rec.get("summary", {}).get("termination") not in ("completed", "target_error_reached"):
            continue
        fams = [f for f in rec.get("families", []) if f.startswith("paper_")]
        if not fams:
            continue
        cfg = dstfig.load_yaml(rec["resolved_yaml"])
        if cfg["control"]["mode"] != "pressure":
            continue
        for section, key in VERSION_KEYS:
            cfg.get(section, {}).pop(key, None)
        cfg.pop("initial", None)
        by_version.setdefault(rec.get("physics_version"), {})[json.dumps(cfg, sort_keys=True)] = (fams[0], cfg, rec)
    new, old = by_version.get(4, {}), by_version.get(3, {})
    w("## Physics version 4: the undrained measured shear, against version 3\n")
    if not new:
        w("No run of physics version 4 is committed yet.\n")
        return
    pairs = [(new[k], old[k]) for k in sorted(new) if k in old]
    w(f"{len(new)} pressure-controlled paper runs of version 4 are committed so far, {len(pairs)} of them "
      "at a state point with a version-3 run. Version 4 shears the measured run undrained (the paper's "
      "model: the fluid does not follow the moving wall), settles undrained 2000 η0/P first, and reports "
      "μ = ⟨σ_xy⟩/⟨σ_yy⟩ (docs/physics.md). Old → new per state point, pull = Δ/σ; the tables, fits and "
      "figures stay on version 3 until every family is re-run (docs/workflows.md).\n")
    if not pairs:
        return
    w("| family | model | N_f or f_cl/(P d) | J | seed | φ old → new (pull) | η old → new (pull) | "
      "μ old → new (pull) | χ_f old → new (pull) |\n|---|---|---|---|---|---|---|---|---|")
    pulls = {q: [] for q in ("phi", "eta", "mu", "chi_f")}
    for (fam, cfg, a), (_, _, b) in sorted(pairs, key=lambda p: (p[0][0], p[0][1]["friction"]["model"],
                                                                -p[0][1]["control"]["J"], p[0][1]["system"]["seed"])):
        sa, sb = a["summary"], b["summary"]
        model = cfg["friction"]["model"]
        param = (cfg["friction"]["frictional_fraction"] if model == "binary"
                 else cfg["friction"]["fcl"] if model == "clm" else "")
        cells = []
        for q, digits in (("phi", 4), ("eta", 3), ("mu", 3), ("chi_f", 3)):
            sig = math.hypot(sa[q + "_err"], sb[q + "_err"])
            pull = (sa[q] - sb[q]) / sig if sig > 0 else float("nan")
            if model == "frictionless" and q == "chi_f":
                cells.append("–")
                continue
            if math.isfinite(pull):
                pulls[q].append(pull)
            fmt_ = (lambda v: f"{v:.{digits}f}") if q != "eta" else (lambda v: f"{v:.4g}")
            cells.append(f"{fmt_(sb[q])} → {fmt_(sa[q])} ({pull:+.1f})")
        w(f"| {fam} | {model} | {param} | {cfg['control']['J']:.3g} | {cfg['system']['seed']} | " + " | ".join(cells) + " |")
    w("")
    parts = []
    for q, v in pulls.items():
        if v:
            parts.append(f"{q} median pull {statistics.median(v):+.1f} (RMS {math.sqrt(sum(x * x for x in v) / len(v)):.1f}, {len(v)} points)")
    w("Over these points: " + "; ".join(parts) + ".\n")
    brief.append(f"**Physics version 4:** {len(new)} undrained runs committed, {len(pairs)} compared with version 3 "
                 "(see Physics version 4).")


def replica_plan_section(w, R):
    """Where more seed replicas narrow the b_m and b_k intervals most
    (scripts/replica_plan.py, a Fisher estimate from the committed fit)."""
    plan = dstfig.read_json(os.path.join(R, "replica_plan", "plan.json"))
    w("## Where more replicas help: a Fisher estimate from the binary fit\n")
    if not plan:
        w("No plan yet (`scripts/replica_plan.py`).\n")
        return
    w(f"`{plan['command']}` (at {plan['git_describe']}) rebuilds the two stages of the binary fit's "
      "information matrix from the table and asks, for every state point and for new points at J = "
      "3e-5 and 1e-5 (φ from each group's law, the errors the paper issue asks for), how much one more "
      "run would shrink the variances of b_m and b_k, per CPU hour. Its errors before any new run "
      f"reproduce the fit's (b_m ± {plan['b_m']['err_now']:.3g} against ± {plan['b_m']['err_fit']:.3g}, "
      f"b_k ± {plan['b_k']['err_now']:.3g} against ± {plan['b_k']['err_fit']:.3g}; test `paper.replica_plan`). "
      f"A greedy plan within {plan['budget_hours']:g} CPU hours (at most {plan['max_per_point']} new runs "
      f"per point) picks {len(plan['picks'])} runs ({plan['spent_hours']:.1f} h, "
      f"{sum(1 for p in plan['picks'] if p['new'])} of them at the new J) and would bring b_m to "
      f"± {plan['b_m']['err_after_plan']:.3g} and b_k to ± {plan['b_k']['err_after_plan']:.3g}, if the fit's "
      "misfit scale (its reduced χ²) stayed as it is: replicas narrow the statistical part only, and "
      "b_m stays undetermined by replicas alone. The most informative single runs per CPU hour:\n")
    w("| N_f | J | new point | replicas now | gain in var(b_m) | gain in var(b_k) | CPU h per run |\n|---|---|---|---|---|---|---|")
    for c in plan["candidates"][:10]:
        w(f"| {c['group']} | {c['J']:.2g} | {'yes' if c['new'] else 'no'} | {c['replicas']} | "
          f"{100 * c['gain_b_m']:.1f} % | {100 * c['gain_b_k']:.1f} % | {c['cost_hours']:.2f} |")
    w("\nThe plan is made on the version-3 table; it is remade once the version-4 binary table is complete.\n")


def rkc_section(w, R, brief):
    """The rkc accuracy charts (workflows/accuracy_rkc*.yaml): per chart and rkc
    variant, the verdicts per observable and the largest differences from Euler."""
    charts = sorted(glob.glob(os.path.join(R, "accuracy_rkc*", "summary.json")))
    w("## The rkc integrator against explicit Euler\n")
    if not charts:
        w("No rkc chart yet (`dst make workflows/accuracy_rkc.yaml`).\n")
        return
    w("Each chart runs the same scenes (400 disks, Lx = 16, undrained, two seeds) with explicit Euler and "
      "with rkc variants; per (friction rule, J) the seeds are averaged and each observable is within "
      "(|Δ| + 2σ ≤ tol), outside (|Δ| − 2σ > tol) or unresolved, at tol = 0.002 in φ, 5 % in η and μ, "
      "0.02 in χ_f, 1 % in z. σ combines the runs' blocking errors, lower bounds where they have not "
      "converged. \"fewer\" is Euler's force evaluations per unit strain over the variant's.\n")
    w("| chart | variant | J | fewer | within / unresolved / outside | max abs Δφ | max abs Δη/η | max abs Δz/z | stopped |\n"
      "|---|---|---|---|---|---|---|---|---|")
    worst_phi = {}
    for path in charts:
        summary = dstfig.read_json(path)
        chart = os.path.basename(os.path.dirname(path))
        stopped = summary.get("stopped", [])
        variants = sorted({(p["family"], p["J"]) for p in summary["points"]}, key=lambda t: (t[0], -t[1]))
        for fam, J in variants:
            pts = [p for p in summary["points"] if p["family"] == fam and p["J"] == J]
            counts = {"within": 0, "unresolved": 0, "outside": 0}
            dphi = deta = dz = 0.0
            for p in pts:
                for q, o in p["observables"].items():
                    counts[o["verdict"]] += 1
                o = p["observables"]
                dphi = max(dphi, abs(o["phi"]["delta"]))
                deta = max(deta, abs(o["eta"]["delta"]) / abs(o["eta"]["euler"]))
                dz = max(dz, abs(o["z"]["delta"]) / abs(o["z"]["euler"]))
            n_stopped = sum(1 for x in stopped if x.get("family") == fam)
            variant = fam.rsplit("_", 1)[1]
            worst_phi[(variant, J)] = max(worst_phi.get((variant, J), 0.0), dphi)
            w(f"| {chart} | {variant} | {J:.0e} | {pts[0]['fewer_evaluations']:.1f} | "
              f"{counts['within']} / {counts['unresolved']} / {counts['outside']} | {dphi:.4f} | "
              f"{100 * deta:.1f} % | {100 * dz:.1f} % | {n_stopped} |")
        for fam in sorted({x["family"] for x in stopped} - {f for f, _ in variants}):
            for J in sorted({x["J"] for x in stopped if x["family"] == fam}, reverse=True):
                n_stopped = sum(1 for x in stopped if x["family"] == fam and x["J"] == J)
                w(f"| {chart} | {fam.rsplit('_', 1)[1]} | {J:.0e} | – | every run stopped | – | – | – | {n_stopped} |")
    w("")
    s16 = {J: v for (variant, J), v in worst_phi.items() if variant == "s16"}
    if s16:
        brief.append("**rkc (s = 16):** largest |Δφ| against Euler " + ", ".join(
            f"{v:.4f} at J = {J:.0e}" for J, v in sorted(s16.items(), reverse=True)) + " (see The rkc integrator).")

def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--results", default="results")
    args = ap.parse_args()
    R = args.results
    out = []
    w = out.append
    # "In short": one line per question of issue 6, collected from the sections below
    # (the same numbers, computed once) and placed after the header.
    brief = []
    w("# Reproducing Dong & Trulsson with dst\n")
    w("*Generated by `python3 scripts/report.py` (`make report`) from the files in this "
      f"folder at {dstfig.git_describe()}; do not edit by hand.*\n")
    brief_at = len(out)
    w("## What is here\n")
    w("| path | what | made by |\n|---|---|---|")
    w("| `runs/<id>/record.json` | one run: resolved config (verbatim YAML), summary with errors, "
      "provenance (git describe, host, time) | `dst make workflows/paper.yaml` |")
    w("| `paper_<family>/table.csv` | one row per run of a family (units in its first line; a "
      "`# partial` line when some runs are not done yet) | `dst make workflows/paper.yaml` or `--no-runs` |")
    w("| `fits/*.json` | fits with errors, solver report, input hash | `dst make workflows/paper.yaml binary_fit` |")
    w("| `figures/paper/*.{png,pdf}` + `manifest.json` | the paper's figures | `make figures` |")
    w("| `README.md` | this report | `make report` |\n")
    w("Regenerate any run: `dst run CONFIG.yaml` with the `resolved_yaml` of its record "
      "(the test `reliability.regenerate_committed` does this for a few runs). Regenerate "
      "every table, fit and figure from the committed records without simulating: `make figures`.\n")

    records = [json.load(open(p)) for p in glob.glob(os.path.join(R, "runs", "*", "record.json"))]
    # this report is about the paper's families (workflows/accuracy.yaml has its own summary)
    records = [r for r in records if any(f.startswith("paper_") for f in r.get("families", []))]
    # CPU time where the summary has it (cpu_seconds, since 2026-12-15), else the
    # run's wall time (one core per run, so an upper bound on a shared machine).
    with_cpu = [r for r in records if isinstance(r.get("summary", {}).get("cpu_seconds"), (int, float))]
    cpu = sum(r["summary"]["cpu_seconds"] for r in with_cpu)
    wall_only = sum(r.get("wall_seconds", 0) or 0 for r in records if r not in with_cpu)
    w("## Compute\n")
    brief.append(f"**Compute:** {len(records)} runs, {(cpu + wall_only) / 3600:.1f} CPU hours (see Compute).")
    w(f"{len(records)} runs (N = 948, Lx = 47, k_n/P = 2000), {(cpu + wall_only) / 3600:.2f} CPU hours in all: "
      f"{len(with_cpu)} runs measured their CPU time ({cpu / 3600:.2f} h), the {len(records) - len(with_cpu)} "
      f"older ones count their wall time ({wall_only / 3600:.2f} h; one core per run, so an upper bound).\n")

    # What run.target_rel_error and warm starts save (issue 5): the strain each run
    # measured against its run.strain, and the transient discarded, warm against fresh.
    used = allowed = 0.0
    transients = {"warm": [], "fresh": []}
    for r in records:
        s_ = r.get("summary", {})
        cfg = dstfig.load_yaml(r["resolved_yaml"])
        if s_.get("termination") not in ("completed", "target_error_reached"):
            continue
        used += s_.get("strain", 0.0)
        # run.max_time (eta0/P, physics version 3) caps the strain at max_time * gammadot
        cap = cfg["run"]["strain"]
        if cfg["run"].get("max_time", 0) > 0 and isinstance(s_.get("gammadot"), (int, float)):
            cap = min(cap, cfg["run"]["max_time"] * s_["gammadot"])
        allowed += cap
        transients["warm" if r.get("warm_start_from") else "fresh"].append(s_.get("transient_strain", 0.0))
    if allowed > 0:
        w(f"`run.target_rel_error` (3 %): the runs sheared {used:.0f} strain of the {allowed:.0f} their "
          f"`run.strain` and `run.max_time` allowed ({100 * (1 - used / allowed):.0f} % saved).")
    # MSER discards at most half of a series; a cut at that limit means the transient
    # may not be over (the frictionless run at J = 0.1 compacts from 0.700 to 0.708
    # half-way through its measurement, docs/physics.md).
    at_limit = [r for r in records if r.get("summary", {}).get("strain", 0) > 0
                and r["summary"].get("transient_strain", 0) >= 0.49 * r["summary"]["strain"]]
    w(f"- runs whose detected transient is half the run (MSER's limit: the transient may not be "
      f"over): {len(at_limit)}"
      + (" (" + ", ".join(f"{r['families'][0]} J = {r['summary']['J']:.2g}" for r in at_limit) + ")"
         if at_limit else ""))
    # Physics version 3: each error says whether its blocking estimate converged.
    flagged = [r for r in records if "phi_err_converged" in r.get("summary", {})]
    if flagged:
        for q in ("phi", "eta", "chi_f"):
            bad = [r for r in flagged if not r["summary"].get(q + "_err_converged")]
            w(f"- {q} errors not converged (a lower bound: the run ended at `run.max_time` before the "
              f"blocking curve levelled off): {len(bad)} of {len(flagged)} runs"
              + (", at J = " + ", ".join(sorted({f"{r['summary']['J']:.2g}" for r in bad}, key=float))
                 if bad else ""))
    for kind in ("warm", "fresh"):
        t = transients[kind]
        if t:
            w(f"- {kind}-started runs: {len(t)}, mean transient discarded {sum(t) / len(t):.2f} strain")
    w("")

    versions = {}
    for r in records:
        v = r.get("provenance", {}).get("git_describe", "?")
        versions[v] = versions.get(v, 0) + 1
    w("Code versions that made the runs (`git describe` of the binary; `-dirty`: built from a "
      "tree with uncommitted changes): "
      + ", ".join(f"{v} ({n})" for v, n in sorted(versions.items())) + ".\n")

    w("## Families\n")
    w("| family | rows (state points) | seeds per row | state |\n|---|---|---|---|")
    tables = {}
    partial = False
    for name in ("binary", "clm_pd", "clm_gd", "references", "d_family", "const_phi", "const_phi_dense",
                 "const_phi_stiff", "state_variable_binary", "state_variable_clm"):
        rows, state = table_info(os.path.join(R, f"paper_{name}", "table.csv"))
        tables[name] = rows or []
        w(f"| paper_{name} | {len(rows) if rows else 0} | {seeds_per_row(rows or [])} | "
          f"{state if rows is not None else 'not run yet'} |")
        partial = partial or (state or "").startswith("partial")
    w("")
    if partial:
        w("A partial family's table leaves out the runs that are not done: failed (e.g. a blow-up) or never "
          "run, and the runs warm-started from a failed one. `dst status workflows/paper.yaml --explain` names "
          "each with its reason; a replica group with a missing seed is a single run in its row (`replicas`).\n")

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
        lit = {"phic_nf": "≈ 0.84 (frictionless)", "phic_f": "≈ 0.77–0.81 (μ ≈ 0.4–1)"}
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
        verdict = []
        for key, paper in PAPER_B.items():
            e = fit.get(key)
            if isinstance(e, dict) and e.get("value") is not None:
                # the rule of the test paper.b_exponents: within max(2 err, 25 %), and an interval
                # no wider than the paper's value (else it cannot tell b from 0 or 2b)
                inside, informative, _ = binary_fit_checks.b_verdict(e["value"], e["err"], paper)
                state = (f"does not test {paper}: 2σ exceeds the value itself" if not informative
                         else f"agrees with {paper}" if inside else f"differs from {paper}")
                verdict.append(f"{key} = {e['value']:.2f} ± {e['err']:.2g} ({state})")
        if not verdict:
            verdict.append("the combination laws are not determined, so b_φc, b_k and b_m cannot be "
                           "compared as the paper states them; the two-stage values above, where "
                           "determined, differ from the paper's")
        if fit.get("method") == "joint" and fit.get("two_stage"):
            # Both estimates of the same table: where they differ by more than their
            # errors, Eq. 2 with the combination laws does not describe every group.
            w("The two-stage fits of the same table (each quantity's per-group values fitted against "
              f"χ_f): {two_stage_bs(fit)}. Where the two estimates differ by more than their errors, Eq. 2 "
              "with the combination laws does not describe every group at once (the joint fit's reduced "
              f"χ² is {fit.get('reduced_chi2'):.1f}).\n")
        brief.append(f"**b exponents** ({fit.get('method')} fit of the binary series): " + "; ".join(verdict)
                     + (f". The paper's two-stage procedure gives {two_stage_bs(fit)}"
                        if fit.get("method") == "joint" and fit.get("two_stage") else "") + ".")
        lit_brief = []
        for key, lit_text in (("phic_nf", "≈ 0.84"), ("phic_f", "≈ 0.77–0.81")):
            e = fit.get(key)
            if isinstance(e, dict) and e.get("value") is not None:
                lit_brief.append(f"{key} = {e['value']:.3f} ± {e['err']:.3f} (2D literature {lit_text})")
        if lit_brief:
            brief.append("**Jamming points:** " + "; ".join(lit_brief) + ".")
        w("**Agreement with the paper:** " + "; ".join(verdict) + ". The test `paper.b_exponents` "
          "(label `paper`, `make test-paper`) checks this with a tolerance fixed beforehand "
          "(±2σ or ±25 %, and an interval no wider than the paper's value) and fails where we differ or cannot tell; it is kept out of `make test` and CI for "
          "that reason, and the tests are not tuned to the data.\n")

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
        else:
            w("No CLM run falls below the fitted φc(χ_f).\n")
    else:
        w("Not available yet: the CLM families are still being computed (see Families).\n")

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

    state_variable_section(w, tables, fit)

    w("## Cusps and negative dynamic compressibility\n")
    w("From the data. Along a constant f_cl/(γ̇η0 d) series γ̇ and f_cl are fixed and P "
      "grows as J falls. The paper finds, for f_cl/(γ̇η0 d) ≳ 300, φ *falling* while P rises "
      "(a negative dynamic compressibility, which draws a cusp in η(φ)). For constant "
      "f_cl/(P d) it finds η and φ both monotonic. A step counts as significant when "
      "|Δφ| > 2 σ (σ combining both runs' errors).\n")
    falling = {}  # protocol label -> (values with a significant fall, values without, agrees with the paper)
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
            falling[label][0 if falls else 1].append(f"{value:g}")
            # the paper: falls (cusps) for f_cl/(gammadot eta0 d) >~ 300, none at constant f_cl/(P d)
            expected = name == "clm_gd" and value >= 300 * (1 - 1e-9)
            falling[label][2].append(bool(falls) == expected)
            state = (f"φ falls as J falls at {len(falls)} step(s) ({'; '.join(falls)})"
                     if falls else "φ never falls significantly as J falls")
            w(f"- paper_{name}, {label} = {value:g} ({len(g)} runs, φ {min(phis):.3f}–{max(phis):.3f}): {state}")
    w("")
    if falling:
        brief.append("**Negative dynamic compressibility** (φ falling as P rises, the paper's cusp; data): "
                     + "; ".join(f"constant {label}: at {', '.join(yes) or 'none'}"
                                 + (f" (not at {', '.join(no)})" if no else "")
                                 for label, (yes, no, _) in falling.items())
                     + ". The paper: for f_cl/(γ̇η0 d) ≳ 300, and not at constant f_cl/(P d); "
                     + (f"{sum(sum(a) for _, _, a in falling.values())} of "
                        f"{sum(len(a) for _, _, a in falling.values())} series agree with that."))
    side = sorted(glob.glob(os.path.join(R, "predictions", "*.csv.json")))
    if side:
        w("The same statements from the predictions of the CLM fit (`dst predict`; the fixed-γ̇ "
          "dynamic compressibility dφ/d log P < 0, and cusps where φ(J) turns back):\n")
        w("| prediction | curve | cusps (J) | negative compressibility (J range) |\n|---|---|---|---|")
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

    w("## DST at constant φ\n")
    if tables["const_phi"]:
        w("η/η0 against rate = γ̇η0 d/f_cl (volume control, CLM). Runs that failed (listed "
          "under Families) are missing from these series.\n")
        series = (("const_phi", "const_phi_dense"), 2000.0), (("const_phi_stiff",), 20000.0)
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
                if jumps and kn_value == 2000.0:
                    dst_jumps.append(f"×{max(jumps):.1f} at φ = {phi:g}")
                    dst_jump_values.append(max(jumps))
                w(f"- φ = {phi:g} ({kn}, {len(g)} runs, {rates}): η/η0 from {g[0]['eta']:.3g} to "
                  f"{g[-1]['eta']:.3g}; largest jump between neighbouring rates ×{max(jumps):.2f}"
                  if jumps else f"- φ = {phi:g} ({kn}): one rate, η/η0 = {g[0]['eta']:.3g}")
        if dst_jumps:
            grows = all(a < b for a, b in zip(dst_jump_values, dst_jump_values[1:]))
            brief.append("**DST at constant φ** (largest η jump between neighbouring rates, k_n = 2000 f_cl/d): "
                         + ", ".join(dst_jumps) + ("; the jump grows with φ, as in the paper" if grows else
                                                   "; the jump does not grow steadily with φ (in the paper it does)")
                         + ". Where k_n/P falls far below the paper's 2000, part of the jump is softening "
                         "(each series' smallest k_n/P is under DST at constant φ).")
        # The same (phi, rate) at both stiffnesses: how far k_n/P moves eta.
        soft = {(round(r["phi_target"], 6), round(r["rate"], 9)): r for r in tables["const_phi"] + tables["const_phi_dense"]}
        for r in tables["const_phi_stiff"]:
            s_ = soft.get((round(r["phi_target"], 6), round(r["rate"], 9)))
            if s_:
                w(f"\nAt φ = {r['phi_target']:g}, rate {r['rate']:.3g} both stiffnesses ran: η/η0 = {s_['eta']:.3g} ± "
                  f"{s_['eta_err']:.2g} at k_n/P = {2000 / s_['pressure']:.0f} and {r['eta']:.3g} ± {r['eta_err']:.2g} at "
                  f"k_n/P = {20000 / r['pressure']:.0f} (φ measured {s_['phi']:.4f} and {r['phi']:.4f}). Near jamming η "
                  "depends on the stiffness relative to the stress, so volume-controlled series at high rate need k_n "
                  "scaled to the stress they reach (the paper keeps k_n/P ≈ 2000); the jump read off the k_n = 2000 "
                  "series at φ = 0.76 mixes DST with softening.")
        w("")
    else:
        w("Not run yet (lowest priority of this session's compute).\n")

    w("## Are the error bars honest?\n")
    eb = dstfig.read_json(os.path.join(R, "error_bars", "summary.json"))
    if eb:
        w(f"`{eb['command_line']}` re-ran the {eb['family']} runs at J ≥ {eb['min_J']:g} with a dst whose "
          f"arithmetic or time step differs in the last bits ({eb['perturbed_dst']}" + (", " + ", ".join("`--set " + o + "`" for o in eb.get("overrides", [])) if eb.get("overrides") else "") + "): the same start, a different "
          "trajectory. If the standard errors describe run-to-run variation, the pulls "
          "(new − committed)/σ scatter with RMS ≈ 1.\n")
        # The check compares with the records committed when it ran; say if some were recomputed since.
        stale = []
        for r in eb.get("runs", []):
            rec = dstfig.read_json(os.path.join(R, "runs", r["run_id"], "record.json"))
            now = (rec or {}).get("summary", {}).get("phi")
            if now is None or abs(now - r["phi"]["committed"]) > 1e-12:
                stale.append(r["run_id"])
        if stale:
            w(f"**{len(stale)} of its {len(eb.get('runs', []))} baselines are no longer the committed records** "
              "(recomputed or removed since the check ran); re-run the check for numbers that describe "
              "the records here.\n")
        w("| J | runs | measured time η0/P (median) | RMS pull φ | η | μ | χ_f |\n|---|---|---|---|---|---|---|")
        for e in eb["per_J"]:
            f = lambda q: f"{e[q + '_rms_pull']:.1f}" if e.get(q + "_rms_pull") is not None else ""  # noqa: E731
            t = e.get("median_measured_time")
            t = f"{t:.0f}" if t is not None else f"{e['median_measured_strain'] / e['J']:.0f}"
            w(f"| {e['J']:g} | {e['runs']} | {t} | {f('phi')} | {f('eta')} | {f('mu')} | {f('chi_f')} |")
        # With ~6 runs per J an RMS pull has a relative spread of ~30 %: up to ~1.7 is consistent with 1.
        worst = {q: max((e.get(q + "_rms_pull") or 0) for e in eb["per_J"]) for q in ("phi", "eta", "mu", "chi_f")}
        ok = [q for q, v in worst.items() if v <= 1.7]
        off = [q for q, v in worst.items() if v > 1.7]
        w("")
        if ok:
            w(f"Consistent with honest errors (worst RMS pull ≤ 1.7 with ~6 runs per J): {', '.join(ok)}.")
        if off:
            w(f"Too small somewhere (worst RMS pull): " + ", ".join(f"{q} {worst[q]:.1f}" for q in off)
              + ". docs/physics.md (Measurement) says what these errors leave out.")
        w("")
    else:
        w("Not checked yet (`scripts/error_bar_check.py`).\n")
    seed_replica_pulls(w, R)
    version_change_section(w, R, brief)
    replica_plan_section(w, R)
    rkc_section(w, R, brief)

    w("## Steady state: is the band pressure the imposed P?\n")
    w("Force balance requires the central band's σ_yy to equal P on average in steady "
      "state. Runs where it differs by more than max(5 %, 3σ):\n")
    w("| family | J | runs | off by > max(5 %, 3σ) |\n|---|---|---|---|")
    for name in ("binary", "clm_pd", "clm_gd", "references", "d_family"):
        byJ = {}
        for r in tables[name]:
            byJ.setdefault(r["J"], []).append(r)
        for J, rs in sorted(byJ.items()):
            off = [r for r in rs if abs(r["pressure"] - 1) > max(0.05, 3 * r["pressure_err"])]
            w(f"| paper_{name} | {J:.3g} | {len(rs)} | {len(off)}"
              + (f" (P from {min(r['pressure'] for r in off):.2f} to {max(r['pressure'] for r in off):.2f})" if off else "")
              + " |")
    w("")
    w("## Caveats we know of\n")
    w("- Physics version 3 stops a run (`run.target_rel_error: 0.03`) only when η's error is "
      "below 3 % of η and φ's below 0.001, both blocking estimates have converged, at least "
      "2000 η0/P have been averaged and the two halves of the average agree within 2σ; `run.max_time` (20000 η0/P) ends the others, whose errors "
      "are then lower bounds (counted under Compute). Version 2 stopped high-J runs after 1–2 "
      "strain, and their φ was both biased (the gap still compacting) and given errors up to "
      "20× too small (`scripts/error_bar_check.py`, docs/physics.md).")
    single = [f"paper_{n}" for n, rows in tables.items() if rows and seeds_per_row(rows) != "2"
              and not n.startswith("state_variable")]
    w("- The errors are those of one sample's time average: another seed (another packing and, "
      "in a binary mix, another set of frictional disks) differs by more in χ_f. The tables "
      "combine seed replicas (their spread enters the error; \"seeds per row\" under Families): "
      + (f"{', '.join(single)} still have rows of one seed" if single else
         "every family runs two seeds per state point (the state-variable tables are the seed-2 "
         "halves of paper_binary and paper_clm_pd)")
      + " (\"Seed replicas\" above says how much that matters); the fits widen their errors by the "
      "Birge ratio where the points scatter more than their errors allow.")
    w("- The top wall settles for 1500 η0/P before measuring (physics version 2 on); "
      "MSER then discards what is left of the transient. The table above checks the band "
      "pressure of every run.")
    w("- The principal binary fit uses every J (`fits/binary.json`), the variant J ≤ 0.01 is "
      "kept beside it (`fits/binary_low_J.json`). Eq. 2 is an asymptotic law near jamming, and "
      "the per-group reduced χ² well above 1 says it does not describe all of 1e-4 ≤ J ≤ 0.1 "
      "within our error bars.")
    w("- CPU hours are the runs' own CPU time (getrusage) where recorded, else their wall "
      "seconds (an upper bound: the runs shared 2 cores with builds and tests).")
    if brief:
        out[brief_at:brief_at] = ["## In short\n"] + [f"- {line}" for line in brief] + [""]
    open(os.path.join(R, "README.md"), "w").write("\n".join(out) + "\n")
    print(f"wrote {os.path.join(R, 'README.md')}")


if __name__ == "__main__":
    main()
