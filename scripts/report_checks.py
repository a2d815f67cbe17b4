"""The report's sections on how far the numbers can be trusted: error bars, seed replicas, the
physics-version change, the replica plan, the rkc integrator, the band pressure and the caveats."""
import glob
import json
import math
import os
import statistics
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "figures"))
import dstfig  # noqa: E402
from report_common import paper, seeds_per_row, settings_in_use, table_partial, table_run_ids  # noqa: E402
from version_change import state_point_key  # noqa: E402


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


def version_change_section(w, R, brief):
    """Physics version 4 (undrained measured shear, mu as a ratio of means) against
    version 3, state point by state point: the records whose resolved configs agree
    except for the version's own keys are the same run made twice. Pulls are
    (new - old)/sqrt(err_new^2 + err_old^2); mu's also contains the change of
    estimator (a ratio of means replaced the mean of ratios)."""
    by_version = {}
    # Paired within a family: a state point two families share (clm_pd and clm_gd, say) is
    # run once per family, warm-started along each family's own chain; a run that belongs to
    # two families (binary and state_variable_binary) is paired once, under the first.
    for path in glob.glob(os.path.join(R, "runs", "*", "record.json")):
        rec = dstfig.read_json(path)
        point = state_point_key(rec)
        if point:
            fams, cfg, key = point
            for fam in fams:  # shown under the run's first paper family
                by_version.setdefault(rec.get("physics_version"), {})[(fam, key)] = (fams[0], cfg, rec)
    # Once the old records are removed (docs/workflows.md, "Changing the physics version"),
    # their summaries come from the file scripts/version_change.py wrote before.
    archive = dstfig.read_json(os.path.join(R, "version_change", "v3_to_v4.json"))
    from_archive = bool(archive) and not by_version.get(3)
    if from_archive:
        for row in archive["old_summaries"]:
            for fam in row["families"]:
                by_version.setdefault(3, {})[(fam, row["key"])] = (
                    row["families"][0], json.loads(row["key"]), {"id": row["id"], "summary": row["summary"]})
    new, old = by_version.get(4, {}), by_version.get(3, {})
    w("## Physics version 4: the undrained measured shear, against version 3\n")
    if not new:
        w("No run of physics version 4 is committed yet.\n")
        return
    pairs, paired = [], set()
    for k in sorted(new):
        if k in old and (new[k][2]["id"], old[k][2]["id"]) not in paired:
            paired.add((new[k][2]["id"], old[k][2]["id"]))
            pairs.append((new[k], old[k]))
    new_runs = {rec["id"] for _, _, rec in new.values()}
    undrained = sorted({dstfig.load_yaml(rec["resolved_yaml"])["run"].get("undrained_settle_time")
                        for _, _, rec in new.values()} - {None})
    where = ("every family is re-run: the version-3 records are removed (git history keeps them, "
             f"`{archive['old_records_from'][:7]}:results/runs`) and their summaries are read from "
             "`version_change/v3_to_v4.json`; every table, fit and figure is of version 4"
             if from_archive else
             "the tables, fits and figures stay on version 3 until every family is re-run (docs/workflows.md)")
    w(f"{len(new_runs)} pressure-controlled paper runs of version 4 are committed, {len(pairs)} of them "
      "at a state point with a version-3 run. Version 4 shears the measured run undrained (the paper's "
      "model: the fluid does not follow the moving wall), settles undrained "
      f"{' or '.join(f'{t:g}' for t in undrained)} η0/P first (`run.undrained_settle_time`), and reports "
      f"μ = ⟨σ_xy⟩/⟨σ_yy⟩ (docs/physics.md). Old → new per state point, pull = Δ/σ; {where}.\n")
    if not pairs:
        return
    w("| family | model | N_f or f_cl/(P d) | J | seed | φ old → new (pull) | η old → new (pull) | "
      "μ old → new (pull) | χ_f old → new (pull) |\n|---|---|---|---|---|---|---|---|---|")
    pulls = {q: [] for q in ("phi", "eta", "mu", "chi_f")}
    for (fam, cfg, a), (_, _, b) in sorted(pairs, key=lambda p: (p[0][0], p[0][1]["friction"]["model"],
                                                                -p[0][1]["control"]["J"], p[0][1]["system"]["seed"],
                                                                p[0][1]["friction"]["frictional_fraction"],
                                                                p[0][1]["friction"]["fcl"])):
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
    if archive and archive.get("binary_fit"):
        version_change_binary_fit(w, archive)
        version_change_clm_excess(w, archive, old, new)
    brief.append(f"**Physics version 4:** {len(new_runs)} undrained runs committed, {len(pairs)} compared with version 3 "
                 "(see Physics version 4).")


def version_change_binary_fit(w, archive):
    """The b exponents of the old and the new paper_binary table, fitted alike by today's
    fitter on the old table's J range (scripts/version_change.py)."""
    bf = archive["binary_fit"]

    def cell(fit, key):
        b = fit["two_stage"][key]
        if b.get("determined") is False:
            return "not determined"
        prof = b.get("profile_95") or {}
        low, high = prof.get("low"), prof.get("high")
        ends = (", 95 % [" + ("–∞" if low is None else f"{low:.2f}") + ", "
                + ("∞" if high is None else f"{high:.2f}") + "]") if prof else ""
        return f"{b['value']:.2f} ± {b['err']:.2g}{ends}"
    w(f"What the change did to the b exponents: the version-3 paper_binary table (`{bf['old_table']}`, "
      f"{bf['old']['rows']} rows) and today's ({bf['new']['rows']} rows), both fitted by today's fitter "
      f"({bf['new']['fitter_git_describe']}) on J ≥ {bf['min_J']:g}, the range the version-3 table had "
      f"(`{archive['command']}`):\n")
    w("| b (two-stage, the paper's estimator) | version 3 | version 4 | paper |\n|---|---|---|---|")
    for key, paper_b in paper.B_EXPONENTS.items():
        w(f"| {key} | {cell(bf['old'], key)} | {cell(bf['new'], key)} | {paper_b:g} |")
    w(f"| joint fit (b_phic, b_k, b_m; reduced χ²) | "
      + " | ".join(", ".join(f"{(fit['joint'][k] or {}).get('value', float('nan')):.2f}" for k in paper.B_EXPONENTS)
                   + f"; {fit['joint_reduced_chi2']:.3g}" for fit in (bf["old"], bf["new"])) + " | |")
    w("")


def clm_excess_over_law(laws, points, min_J):
    """Signed ln(eta / Eq. 4) at the run's phi and chi_f of the CLM runs (paper_clm_pd,
    paper_clm_gd) at J >= min_J, against the binary laws `laws`; runs at or past the
    law's phic(chi_f) are left out. points: the section's (family, key) -> (first
    family, config, record) map of one physics version."""
    fit = {"laws": laws}
    out, seen = [], set()
    for (fam, _), (_, cfg, rec) in points.items():
        if fam not in ("paper_clm_pd", "paper_clm_gd") or rec["id"] in seen:
            continue
        if cfg["control"]["J"] < min_J * (1 - 1e-9):
            continue
        seen.add(rec["id"])
        s = rec["summary"]
        pred = dstfig.eta_model(fit, s["phi"], s["chi_f"])
        if pred > 0:
            out.append(math.log(s["eta"] / pred))
    return out


def version_change_clm_excess(w, archive, old, new):
    """The CLM runs' excess over the binary law at their measured chi_f (Eq. 4), old
    runs against the old binary table's laws and new runs against the new table's,
    both fitted by today's fitter on the old table's J range (the fits above)."""
    bf = archive["binary_fit"]
    if not (bf["old"].get("laws") and bf["new"].get("laws")):
        return
    old_d = clm_excess_over_law(bf["old"]["laws"], old, bf["min_J"])
    new_d = clm_excess_over_law(bf["new"]["laws"], new, bf["min_J"])
    if not (old_d and new_d):
        return

    def describe(d):
        return (f"median Δ ln η {statistics.median(d):+.2f}, median |Δ ln η| "
                f"{statistics.median(abs(x) for x in d):.2f}, the CLM the more viscous in {sum(x > 0 for x in d)} "
                f"of {len(d)}")
    w(f"What the change did to the CLM excess over the binary law (Eq. 4 at each run's φ and χ_f; the "
      f"paper_clm_pd and paper_clm_gd runs at J ≥ {bf['min_J']:g}, each version's runs against its own "
      f"binary fit above): version 3 {describe(old_d)}; version 4 {describe(new_d)}.\n")


def m_order_text(R):
    """Whether the binary fit's per-group m rise monotonically with chi_f, as Eq. 3's
    m(chi) = m_f chi^b + m_nf (1 - chi^b) must: read from fits/binary.json."""
    fit = dstfig.read_json(os.path.join(R, "fits", "binary.json"))
    groups = sorted((g["chi"]["value"], g["m"]["value"]) for g in (fit or {}).get("groups", []) if g.get("determined"))
    if len(groups) < 3:
        return ""
    steps = [b[1] - a[1] for a, b in zip(groups, groups[1:])]
    listed = ", ".join(f"{m:.2f}" for _, m in groups)
    if all(d >= 0 for d in steps) or all(d <= 0 for d in steps):
        return f" (m = {listed} by rising χ_f: monotonic)"
    return f" that are not monotonic (m = {listed} by rising χ_f)"


def replica_plan_section(w, R):
    """Where more seed replicas narrow the b_m and b_k intervals most
    (scripts/replica_plan.py, a Fisher estimate from the committed fit)."""
    plan = dstfig.read_json(os.path.join(R, "replica_plan", "plan.json"))
    w("## Where more replicas help: a Fisher estimate from the binary fit\n")
    if not plan:
        w("No plan yet (`scripts/replica_plan.py`).\n")
        return
    new_J = sorted({p["J"] for p in plan["candidates"] if p["new"]}, reverse=True)
    new_text = (" and for new points at J = " + ", ".join(f"{J:g}" for J in new_J) +
                " (φ from each group's law, the errors the paper issue asks for)") if new_J else ""
    # Determined means the paper test's rule (python/dst_results/paper.py): a 95 %
    # half-width of at most half the paper's value, here on the Gaussian reading.
    verdicts = []
    for q in ("b_m", "b_k"):
        half = paper.INTERVAL_SIGMAS * plan[q]["err_after_plan"]
        limit = paper.MAX_HALF_WIDTH * paper.B_EXPONENTS[q]
        verdicts.append(f"{q} would {'be determined' if half <= limit else 'still be undetermined'} "
                        f"(1.96 σ = {half:.2g} against half the paper's {paper.B_EXPONENTS[q]:g}, {limit:.2g})")
    w(f"The `replica_plan` target of workflows/paper.yaml (`dst make workflows/paper.yaml replica_plan`, "
      f"which runs `{plan['command']}`; made at {plan['git_describe']}, and remade whenever the binary table or "
      "its fit changes) rebuilds the two stages of the binary fit's "
      f"information matrix from the table and asks, for every state point{new_text}, how much one more "
      "run would shrink the variances of b_m and b_k, per CPU hour. Its errors before any new run "
      f"reproduce the fit's (b_m ± {plan['b_m']['err_now']:.3g} against ± {plan['b_m']['err_fit']:.3g}, "
      f"b_k ± {plan['b_k']['err_now']:.3g} against ± {plan['b_k']['err_fit']:.3g}; test `paper.replica_plan`). "
      f"A greedy plan within {plan['budget_hours']:g} CPU hours (at most {plan['max_per_point']} new runs "
      f"per point) picks {len(plan['picks'])} runs ({plan['spent_hours']:.1f} h"
      + (f", {sum(1 for p in plan['picks'] if p['new'])} of them at the new J" if new_J else "") +
      f") and would bring b_m to ± {plan['b_m']['err_after_plan']:.3g} and b_k to "
      f"± {plan['b_k']['err_after_plan']:.3g}, if the fit's misfit scale (its reduced χ²) stayed as it is "
      "(replicas narrow the statistical part only): " + "; ".join(verdicts) + ". The most informative single runs per CPU hour:\n")
    w("| N_f | J | new point | replicas now | gain in var(b_m) | gain in var(b_k) | CPU h per run |\n|---|---|---|---|---|---|---|")
    for c in plan["candidates"][:10]:
        w(f"| {c['group']} | {c['J']:.2g} | {'yes' if c['new'] else 'no'} | {c['replicas']} | "
          f"{100 * c['gain_b_m']:.1f} % | {100 * c['gain_b_k']:.1f} % | {c['cost_hours']:.2f} |")
    uniform = plan.get("uniform_replication")
    if uniform:
        needs = [f"{q} r = {uniform[q]['replication_factor']:.2g} ({uniform[q]['extra_cpu_hours']:.3g} CPU h more)"
                 for q in ("b_m", "b_k")]
        w(f"\nWhat replicas alone would take (`uniform_replication` in the plan): every run of the table repeated "
          f"r times (its runs cost {uniform['table_cpu_hours']:.3g} CPU h) divides both variances by r, so the "
          f"paper test's rule would be met at " + "; ".join(needs) + ". That is the optimistic bound: it "
          f"keeps the fits' misfit scales, and those are large: per-group Birge ratios up to "
          f"{uniform['largest_group_error_scale']:.2g} (Eq. 2 with one m per group does not fit all its J within "
          f"their errors), stage-2 ones of {uniform['b_m']['stage2_error_scale']:.2g} for m and "
          f"{uniform['b_k']['stage2_error_scale']:.2g} for k (Eq. 3 is monotonic in χ_f, against per-group "
          f"values{m_order_text(R)}). Where the misfit is the law's, not noise, replicas shrink the errors and "
          "raise the misfit scale alike, and the b intervals do not narrow.")
    # Which table the plan was made on: the physics versions of its rows' runs, and
    # whether it was complete (read from the table and its records, never typed).
    table = os.path.join(R, "paper_binary", "table.csv")
    versions = set()
    for run_id in table_run_ids(table):
        rec = dstfig.read_json(os.path.join(R, "runs", run_id, "record.json"))
        if rec:
            versions.add(rec.get("physics_version"))
    partial = table_partial(table) if os.path.exists(table) else "missing"
    w(f"\nThe plan is made on the binary table of physics version "
      f"{' and '.join(str(v) for v in sorted(versions)) or '?'} ({'partial: ' + partial if partial else 'complete'}).\n")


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


def rms_pull_bound(n, alpha):
    """The 1 - alpha quantile of the RMS of n standard normal pulls, sqrt(chi2_n / n),
    by the Wilson-Hilferty approximation of the chi-square quantile (good to ~1 % at
    n >= 3)."""
    z = statistics.NormalDist().inv_cdf(1 - alpha)
    c = 2 / (9 * n)
    return math.sqrt((1 - c + z * math.sqrt(c)) ** 3)


def error_bar_section(w, R):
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
        # An RMS pull of n honest runs is sqrt(chi2_n / n): consistent when every J's is
        # below its 95 % bound, the level split over the J's (each is one test).
        per_J = eb["per_J"]
        bounds = {e["J"]: rms_pull_bound(e["runs"], 0.05 / len(per_J)) for e in per_J}
        worst = {q: max((e.get(q + "_rms_pull") or 0) for e in per_J) for q in ("phi", "eta", "mu", "chi_f")}
        ok = [q for q in worst if all((e.get(q + "_rms_pull") or 0) <= bounds[e["J"]] for e in per_J)]
        off = [q for q in worst if q not in ok]
        w("")
        if ok:
            limits = sorted({f"{bounds[e['J']]:.2f} with {e['runs']} runs" for e in per_J})
            w("Consistent with honest errors (every J's RMS pull below the 95 % bound for its number of runs, "
              f"the level split over the {len(per_J)} J: {', '.join(limits)}): {', '.join(ok)}.")
        if off:
            w("Too small somewhere (worst RMS pull): " + ", ".join(f"{q} {worst[q]:.1f}" for q in off)
              + ". docs/physics.md (Measurement) says what these errors leave out.")
        w("")
    else:
        w("Not checked yet (`scripts/error_bar_check.py`).\n")


def pressure_balance_section(w, tables):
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


def caveats_section(w, records, tables):
    pressure = [r for r in records if r["config"]["control"].get("mode") == "pressure"]
    w("## Caveats we know of\n")
    w(f"- A run stops early (`run.target_rel_error`: {settings_in_use(records, 'run', 'target_rel_error')}) "
      "only when η's error is below that fraction of η and φ's below `run.target_phi_error` "
      f"({settings_in_use(records, 'run', 'target_phi_error')}), both blocking estimates have converged, at least "
      f"`run.min_measure_time` ({settings_in_use(records, 'run', 'min_measure_time', ' η0/P')}) has been averaged "
      "and the two halves of the average agree within 2σ (physics version 3 on); `run.max_time` "
      f"({settings_in_use(records, 'run', 'max_time', ' η0/P', unset=0)}, where set) ends the others, whose errors "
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
    w(f"- Under pressure control the top wall settles for `run.settle_time` "
      f"({settings_in_use(pressure, 'run', 'settle_time', ' η0/P')}) with the drained fluid"
      + (f", then for `run.undrained_settle_time` ({settings_in_use([r for r in pressure if r['physics_version'] >= 4], 'run', 'undrained_settle_time', ' η0/P')}) "
         "with the measured, undrained one (physics version 4)" if any(r["physics_version"] >= 4 for r in pressure) else "")
      + ", before measuring; MSER then discards what is left of the transient. The table above checks the band "
      "pressure of every run.")
    w("- The principal binary fit uses every J (`fits/binary.json`), the variant J ≤ 0.01 is "
      "kept beside it (`fits/binary_low_J.json`). Eq. 2 is an asymptotic law near jamming, and "
      "the per-group reduced χ² well above 1 says it does not describe all of "
      + (f"{min(r['J'] for r in tables['binary']):.2g} ≤ J ≤ {max(r['J'] for r in tables['binary']):.2g} "
         if tables["binary"] else "the J range ")
      + "within our error bars.")
    w("- CPU hours are the runs' own CPU time (getrusage) where recorded, else their wall "
      "seconds (an upper bound: the runs shared 2 cores with builds and tests).")
