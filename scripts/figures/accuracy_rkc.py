"""The rkc accuracy chart (workflows/accuracy_rkc.yaml): every rkc variant against
explicit Euler on the same scenes.

    accuracy_rkc.py --results RESULTS --output FOLDER --input TABLE.csv ...

Each input is the table of one family of the chart; the family of the same prefix
ending in _euler (accuracy_rkc_euler, accuracy_rkc_low_clm_euler) is its reference. Runs are read from their records (results/runs/<id>/record.json,
matched on the family name), so every number here has a record behind it. For each
(friction rule, J) the seeds are averaged (mean, standard error from the runs'
errors), and each observable gets
  delta = rkc - euler, sigma = the combined standard error, and a verdict:
  within (|delta| + 2 sigma <= tol), outside (|delta| - 2 sigma > tol) or
  unresolved (neither) at the tolerances below,
plus the force evaluations per unit strain of each integrator (exact, from dt and
the stage count). Runs that stopped (the rkc displacement guard, a blow-up) are
listed with their message. Writes FOLDER/summary.json and FOLDER/accuracy_rkc.{png,pdf}.
"""
import argparse
import glob
import json
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import dstfig  # noqa: E402
from dstfig import plt  # noqa: E402

# Tolerances of the chart: phi absolute, the others relative (z: 1 %, the most
# sensitive observable: weak contacts flicker inside a large step).
TOLERANCES = {"phi": ("abs", 0.002), "eta": ("rel", 0.05), "mu": ("rel", 0.05),
              "chi_f": ("abs", 0.02), "z": ("rel", 0.01)}
DONE = ("completed", "target_error_reached")


def records_of(results, family):
    out = []
    for path in sorted(glob.glob(os.path.join(results, "runs", "*", "record.json"))):
        r = dstfig.read_json(path)
        if r and family in r.get("families", []):
            out.append(r)
    return out


def variant_label(run_config):
    """The family suffix of a chart's variant: euler, s<stages> (eps = 2) or weak."""
    r = run_config["run"]
    if r.get("integrator", "euler") != "rkc":
        return "euler"
    if float(r.get("rkc_damping", 2.0)) < 1.0:
        return "weak"
    return f"s{int(r.get('rkc_stages', 16))}"


def stopped_runs(results, families, chart_J):
    """Runs of this chart that stopped (the rkc displacement guard, a blow-up): no
    record, a failed.json with the reason and the run.yaml. A stopped run belongs to
    the input family whose variant (integrator, stages, damping) it has, at a J of
    the chart (the J its Euler reference ran at)."""
    out = []
    for path in sorted(glob.glob(os.path.join(results, "runs", "*", "failed.json"))):
        run_yaml = os.path.join(os.path.dirname(path), "run.yaml")
        if not os.path.exists(run_yaml):
            continue
        config = dstfig.load_yaml(open(run_yaml).read())
        if float(config["control"]["J"]) not in chart_J or config["system"]["n"] != 400:
            continue
        label = variant_label(config)
        fams = [f for f in families if f.rsplit("_", 1)[1] == label]
        if not fams:
            continue
        failed = dstfig.read_json(path) or {}
        model = config["friction"]["model"]
        out.append({"run_id": os.path.basename(os.path.dirname(path)), "family": fams[0], "model": model,
                    "J": float(config["control"]["J"]), "seed": config["system"]["seed"],
                    "message": failed.get("reason", failed.get("message", ""))})
    return out


def scene(record):
    """(friction rule, J): the rule labelled with f_cl/(P d) under the CLM."""
    c = dstfig.load_yaml(record["resolved_yaml"])
    model = c["friction"]["model"]
    if model == "clm":
        model = f"clm {float(c['friction']['fcl']):g}"
    return (model, float(c["control"]["J"])), c


def evaluations_per_strain(config, summary):
    stages = config["run"].get("rkc_stages", 16) if config["run"]["integrator"] == "rkc" else 1
    return stages / (summary["gammadot"] * summary["dt"])


def seed_mean(records, key):
    values = [r["summary"][key] for r in records]
    errs = [r["summary"][key + "_err"] for r in records]
    n = len(values)
    return sum(values) / n, math.sqrt(sum(e * e for e in errs)) / n


def verdict(key, delta, sigma, ref):
    kind, tol = TOLERANCES[key]
    scale = abs(ref) if kind == "rel" else 1.0
    d, s = abs(delta) / scale, sigma / scale
    if d + 2 * s <= tol:
        return "within"
    if d - 2 * s > tol:
        return "outside"
    return "unresolved"


def reference_of(fam):
    """The Euler family a variant family is compared with: the same prefix, ending in _euler."""
    return fam.rsplit("_", 1)[0] + "_euler"


def finished_runs_by_scene(results, families):
    """family -> {(friction rule, J): [(record, resolved config), ...]} of the runs that finished."""
    by_family = {}
    for fam in families:
        grouped = {}
        for r in records_of(results, fam):
            if r["summary"].get("termination") not in DONE:
                continue
            key, config = scene(r)
            grouped.setdefault(key, []).append((r, config))
        by_family[fam] = grouped
    return by_family


def compare_scene(fam, key, runs, ref_runs):
    """One point of the chart: the variant's runs of a scene against the Euler runs of
    the same seeds, each observable's delta, sigma and verdict; None without a pair."""
    ref_seeds = {r["summary"]["seed"]: r for r, _ in ref_runs}
    pairs = [(r, ref_seeds[r["summary"]["seed"]]) for r, _ in runs if r["summary"]["seed"] in ref_seeds]
    if not pairs:
        return None
    config = runs[0][1]
    ref_config = ref_runs[0][1]
    point = {"family": fam, "reference_family": reference_of(fam), "model": key[0], "J": key[1], "seeds": sorted(p[0]["summary"]["seed"] for p in pairs),
             "run_ids": [p[0]["id"] for p in pairs], "reference_run_ids": [p[1]["id"] for p in pairs],
             "integrator": config["run"]["integrator"], "rkc_stages": config["run"].get("rkc_stages"),
             "rkc_damping": config["run"].get("rkc_damping"),
             "evaluations_per_strain": evaluations_per_strain(config, pairs[0][0]["summary"]),
             "reference_evaluations_per_strain": evaluations_per_strain(ref_config, pairs[0][1]["summary"]),
             "cpu_seconds": sum(p[0]["summary"]["cpu_seconds"] for p in pairs),
             "reference_cpu_seconds": sum(p[1]["summary"]["cpu_seconds"] for p in pairs),
             "observables": {}}
    point["fewer_evaluations"] = point["reference_evaluations_per_strain"] / point["evaluations_per_strain"]
    for obs in TOLERANCES:
        if key[0] == "frictionless" and obs == "chi_f":  # no frictional contact at all
            continue
        a, ea = seed_mean([p[0] for p in pairs], obs)
        b, eb = seed_mean([p[1] for p in pairs], obs)
        sigma = math.hypot(ea, eb)
        point["observables"][obs] = {"rkc": a, "rkc_err": ea, "euler": b, "euler_err": eb,
                                     "delta": a - b, "sigma": sigma,
                                     "z": (a - b) / sigma if sigma > 0 else math.inf,
                                     "verdict": verdict(obs, a - b, sigma, b)}
    return point


def chart_summary(results, families):
    """The content of summary.json: every variant's points against its Euler reference
    and the runs of the chart that stopped."""
    by_family = finished_runs_by_scene(results, families)
    summary = {"schema": "dst.accuracy_rkc_summary", "schema_version": 1, "git_describe": dstfig.git_describe(),
               "references": sorted(f for f in families if f.endswith("_euler")), "tolerances": {k: {"kind": v[0], "tol": v[1]} for k, v in TOLERANCES.items()},
               "points": [], "stopped": []}
    chart_J = {key[1] for fam in families if fam.endswith("_euler") for key in by_family[fam]}
    summary["stopped"] = stopped_runs(results, families, chart_J)
    for fam in families:
        if fam.endswith("_euler"):
            continue
        ref = by_family.get(reference_of(fam), {})
        for key, runs in sorted(by_family[fam].items()):
            if key not in ref:
                continue
            point = compare_scene(fam, key, runs, ref[key])
            if point is not None:
                summary["points"].append(point)
    return summary


def draw_z_chart(summary, families, output):
    """One panel per observable: z-score of rkc - euler per variant and scene."""
    obs_list = list(TOLERANCES)
    fig, axes = plt.subplots(1, len(obs_list), figsize=(2.3 * len(obs_list), 3.0), sharey=True)
    variants = [f for f in families if not f.endswith("_euler")]
    scenes = sorted({(p["model"], p["J"]) for p in summary["points"]})
    for ax, obs in zip(axes, obs_list):
        for vi, fam in enumerate(variants):
            for si, sc in enumerate(scenes):
                pts = [p for p in summary["points"] if p["family"] == fam and (p["model"], p["J"]) == sc]
                if not pts or obs not in pts[0]["observables"]:
                    continue
                o = pts[0]["observables"][obs]
                color = {"within": "C2", "outside": "C3", "unresolved": "C7"}[o["verdict"]]
                ax.plot(max(-6, min(6, o["z"])), si + 0.15 * (vi - len(variants) / 2), "o", color=color, ms=3)
        ax.axvline(-2, color="k", lw=0.4, ls=":")
        ax.axvline(2, color="k", lw=0.4, ls=":")
        ax.set_xlim(-6.5, 6.5)
        ax.set_title(obs, fontsize=8)
        ax.set_xlabel("(rkc - euler)/sigma", fontsize=7)
    axes[0].set_yticks(range(len(scenes)))
    axes[0].set_yticklabels([f"{m} J={J:g}" for m, J in scenes], fontsize=6)
    fig.suptitle("rkc vs Euler: " + ", ".join(v.rsplit("_", 1)[1] for v in variants)
                 + " (offset in that order; green within, red outside, grey unresolved)", fontsize=7)
    fig.tight_layout()
    dstfig.check_text_fits(fig, "accuracy_rkc")
    for ext in ("png", "pdf"):
        fig.savefig(os.path.join(output, f"accuracy_rkc.{ext}"))


def draw_cost_chart(summary, output):
    """Error against cost: per observable, |delta|/tol (with its 2 sigma bar) against
    the force evaluations per unit strain, Euler at 1 (|delta| = 0 by definition)."""
    fig2, axes2 = plt.subplots(1, 3, figsize=(7.5, 2.6), sharey=True)
    for ax, obs in zip(axes2, ("phi", "eta", "z")):
        kind, tol = TOLERANCES[obs]
        for p in summary["points"]:
            if obs not in p["observables"]:
                continue
            o = p["observables"][obs]
            scale = tol * (abs(o["euler"]) if kind == "rel" else 1.0)
            ax.errorbar(p["evaluations_per_strain"], abs(o["delta"]) / scale, yerr=2 * o["sigma"] / scale,
                        fmt="o", ms=3, lw=0.6, color={"within": "C2", "outside": "C3", "unresolved": "C7"}[o["verdict"]])
            ax.plot(p["reference_evaluations_per_strain"], 0.0, "ks", ms=3)
        ax.axhline(1.0, color="k", lw=0.5, ls=":")
        ax.set_xscale("log")
        ax.set_title(f"{obs} (tol {tol:g}{' rel.' if kind == 'rel' else ''})", fontsize=8)
        ax.set_xlabel("force evaluations per unit strain", fontsize=7)
    axes2[0].set_ylabel("|rkc - euler| / tol", fontsize=7)
    fig2.suptitle("error against cost; Euler: black squares", fontsize=7)
    fig2.tight_layout()
    dstfig.check_text_fits(fig2, "accuracy_rkc_cost")
    for ext in ("png", "pdf"):
        fig2.savefig(os.path.join(output, f"accuracy_rkc_cost.{ext}"))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--results", required=True)
    ap.add_argument("--output", required=True)
    ap.add_argument("--input", action="append", default=[])
    args = ap.parse_args()
    os.makedirs(args.output, exist_ok=True)
    families = [os.path.basename(os.path.dirname(p)) for p in args.input]
    summary = chart_summary(args.results, families)
    with open(os.path.join(args.output, "summary.json"), "w") as f:
        json.dump(summary, f, indent=1)
    draw_z_chart(summary, families, args.output)
    draw_cost_chart(summary, args.output)
    print(f"accuracy_rkc: {len(summary['points'])} points, {len(summary['stopped'])} stopped runs")
    return 0


if __name__ == "__main__":
    sys.exit(main())
