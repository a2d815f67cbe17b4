"""Accuracy against cost (issue 5): error of eta and phi against CPU seconds.

    accuracy.py --results RESULTS --output FOLDER [--prefix accuracy_] --input TABLE.csv ...

Each input is a family table of workflows/accuracy.yaml (prefix accuracy_, J = 1e-2) or
workflows/accuracy_low_J.yaml (prefix accuracy_low_J_, J = 1e-3). The run of the family
`<prefix>reference` is the converged reference; every other run differs from the
reference scene in one setting (dt_factor, strain, k_n/P, N, integrator). For each
run we read its record (results/runs/<id>/record.json) for the resolved settings
and the CPU cost (wall seconds of its one core), and chart
  |eta - eta_ref| / eta_ref  and  |phi - phi_ref|
with error bars combining both runs' standard errors. Runs that failed (a blow-up
past the stability limit) have no table row; they are listed from their
failed.json and marked on the chart. Writes FOLDER/accuracy.{png,pdf} and
FOLDER/summary.json (every point with its verdict: within 5 % in eta and 0.002 in
phi at 2 sigma, outside at 2 sigma, or unresolved by these run lengths; and the
cheapest point within).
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

ETA_TOL, PHI_TOL = 0.05, 0.002
SWEEPS = {  # family after the prefix -> (label, the setting it varies, how to read it from the config)
    "dt": ("dt_factor", lambda c: c["run"]["dt_factor"]),
    "strain": ("strain", lambda c: c["run"]["strain"]),
    "kn": ("k_n/P", lambda c: c["contact"]["kn"]),
    "n256": ("N", lambda c: c["system"]["n"]),
    "n4096": ("N", lambda c: c["system"]["n"]),
    "integrator": ("integrator", lambda c: c["run"]["integrator"]),
}
COLORS = {"dt_factor": "C0", "strain": "C1", "k_n/P": "C2", "N": "C3", "integrator": "C4"}



def cost_seconds(summary):
    """A run's cost: its CPU time when the summary records it (cpu_seconds), else its
    wall time (records made before cpu_seconds existed; an upper bound when shared)."""
    cpu = summary.get("cpu_seconds")
    return cpu if isinstance(cpu, (int, float)) and cpu == cpu else summary["wall_seconds"]

def load_point(results, row, versions=None):
    """The run's resolved config and summary; adds its physics version to `versions`."""
    record = dstfig.read_json(os.path.join(results, "runs", row["run_id"], "record.json"))
    config = dstfig.load_yaml(record["resolved_yaml"])
    if versions is not None:
        versions.add(record.get("physics_version"))
    return config, record["summary"]


def failed_runs(results, seed, J):
    """Runs of this regime that failed: their run.yaml carries the regime's seed and J
    (each accuracy workflow has its own seed) and their failed.json the reason."""
    out = []
    for path in glob.glob(os.path.join(results, "runs", "*", "failed.json")):
        folder = os.path.dirname(path)
        run_yaml = os.path.join(folder, "run.yaml")
        if not os.path.exists(run_yaml):
            continue
        config = dstfig.load_yaml(open(run_yaml).read())
        if config.get("system", {}).get("seed") != seed or config.get("control", {}).get("J") != J:
            continue
        reason = json.load(open(path)).get("reason", "")
        out.append({"id": os.path.basename(folder), "dt_factor": config["run"].get("dt_factor"),
                    "kn": config.get("contact", {}).get("kn"), "reason": reason[:300]})
    return out


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--results", required=True)
    ap.add_argument("--output", required=True)
    ap.add_argument("--input", action="append", default=[])
    ap.add_argument("--prefix", default="accuracy_", help="family name prefix of this regime's workflow")
    args = ap.parse_args()
    os.makedirs(args.output, exist_ok=True)
    tables = {os.path.basename(os.path.dirname(p)): dstfig.read_table(p) for p in args.input}
    ref_rows = tables.get(args.prefix + "reference", [])
    summary = {"schema": "dst.accuracy_summary", "schema_version": 1, "git_describe": dstfig.git_describe(),
               "tolerances": {"eta_rel": ETA_TOL, "phi_abs": PHI_TOL}, "points": [], "failed": []}
    if not ref_rows:
        summary["note"] = "no reference run yet: nothing to chart"
        json.dump(summary, open(os.path.join(args.output, "summary.json"), "w"), indent=1)
        print("accuracy: no reference run yet")
        return 0
    ref = ref_rows[0]
    versions = set()  # the physics versions of the charted records (the report names them)
    ref_config, ref_summary = load_point(args.results, ref, versions)
    summary["reference"] = {"run_id": ref["run_id"], "replicas": int(ref.get("replicas", 1) or 1),
                            "eta": ref["eta"], "eta_err": ref["eta_err"],
                            "phi": ref["phi"], "phi_err": ref["phi_err"],
                            "cpu_seconds": cost_seconds(ref_summary),
                            "dt_factor": ref_config["run"]["dt_factor"], "strain": ref_config["run"]["strain"]}
    fig, axes = plt.subplots(1, 2, figsize=(6.8, 2.8))
    seen = set()
    for suffix, (label, read) in SWEEPS.items():
        family = args.prefix + suffix
        for row in tables.get(family, []):
            config, s = load_point(args.results, row, versions)
            cost = cost_seconds(s)
            d_eta = abs(row["eta"] - ref["eta"]) / ref["eta"]
            e_eta = math.hypot(row["eta_err"], ref["eta_err"]) / ref["eta"]
            d_phi = abs(row["phi"] - ref["phi"])
            e_phi = math.hypot(row["phi_err"], ref["phi_err"])
            value = read(config)
            # With error bars of the same size as the tolerances a point estimate
            # decides nothing: "within" needs the error +2 sigma inside both
            # tolerances, "outside" needs it -2 sigma outside one; else "unresolved".
            if d_eta + 2 * e_eta <= ETA_TOL and d_phi + 2 * e_phi <= PHI_TOL:
                verdict = "within"
            elif d_eta - 2 * e_eta > ETA_TOL or d_phi - 2 * e_phi > PHI_TOL:
                verdict = "outside"
            else:
                verdict = "unresolved"
            within = verdict == "within"
            summary["points"].append({"family": family, "setting": label, "value": value, "run_id": row["run_id"],
                                      "cpu_seconds": cost, "eta_rel_error": d_eta, "eta_rel_error_err": e_eta,
                                      "phi_abs_error": d_phi, "phi_abs_error_err": e_phi,
                                      # signed: which way the setting moves the answer
                                      "eta_rel_delta": (row["eta"] - ref["eta"]) / ref["eta"],
                                      "phi_delta": row["phi"] - ref["phi"],
                                      "replicas": int(row.get("replicas", 1) or 1),
                                      "verdict": verdict, "within_tolerance": within})
            color = COLORS[label]
            for ax, d, e in ((axes[0], d_eta, e_eta), (axes[1], d_phi, e_phi)):
                ax.errorbar([cost], [max(d, 1e-5)], yerr=[[min(e, max(d, 1e-5) * 0.9)], [e]], fmt="o", color=color,
                            label=label if (label not in seen and ax is axes[0]) else None)
                ax.annotate(f"{value:g}" if isinstance(value, (int, float)) else str(value), (cost, max(d, 1e-5)),
                            fontsize=5, xytext=(2, 2), textcoords="offset points")
            seen.add(label)
    summary["failed"] = failed_runs(args.results, ref_config["system"]["seed"], ref_config["control"]["J"])
    for ax, tol, name in ((axes[0], ETA_TOL, r"$|\eta-\eta_{ref}|/\eta_{ref}$"),
                          (axes[1], PHI_TOL, r"$|\phi-\phi_{ref}|$")):
        ax.axhline(tol, ls="--", lw=0.8, color="0.4")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("CPU seconds (one core)")
        ax.set_ylabel(name)
    ref_cost = summary["reference"]["cpu_seconds"]
    for ax in axes:
        ax.axvline(ref_cost, ls=":", lw=0.8, color="k")
    summary["physics_versions"] = sorted(v for v in versions if v is not None)
    summary["regime"] = {"J": ref_config["control"]["J"], "fcl": ref_config["friction"]["fcl"],
                         "phi_reference": ref["phi"]}
    axes[0].set_title(f"J = {ref_config['control']['J']:g}, CLM f_cl/(P d) = {ref_config['friction']['fcl']:g}; reference: dt_factor "
                      f"{summary['reference']['dt_factor']:g}, {summary['reference']['strain']:g} strain (dotted)"
                      + (f"; rows with seed replicas are their mean (reference: {int(ref['replicas'])} seeds), "
                         "cost per run" if int(ref.get("replicas", 1) or 1) > 1 else ""),
                      fontsize=6, loc="left")
    if summary["failed"]:
        text = "blew up: " + ", ".join(f"dt_factor {f['dt_factor']}" for f in summary["failed"])
        axes[1].set_title(text, fontsize=6, loc="left", color="C3")
    axes[0].legend(loc="lower left")
    within = [p for p in summary["points"] if p["within_tolerance"]]
    if within:
        cheapest = min(within, key=lambda p: p["cpu_seconds"])
        summary["cheapest_within_tolerance"] = cheapest
    dstfig.check_text_fits(fig, "accuracy")
    for ext in ("png", "pdf"):
        fig.savefig(os.path.join(args.output, f"accuracy.{ext}"))
    json.dump(summary, open(os.path.join(args.output, "summary.json"), "w"), indent=1)
    print(f"accuracy: {len(summary['points'])} points, {len(summary['failed'])} failed, wrote {args.output}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
