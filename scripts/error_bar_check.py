"""Are the committed error bars honest? Re-run committed runs with a perturbed trajectory
and compare: the pull (new - committed) / sqrt(err_new^2 + err_committed^2) of each
quantity should scatter with a standard deviation of about 1 if the stated standard
errors describe run-to-run variation.

    error_bar_check.py --dst DST_PERTURBED --results results --output results/error_bars
                       [--family paper_binary] [--min-J 1e-3] [--max-J 1] [--jobs 2]
                       [--set run.dt_factor=0.40000004]

DST_PERTURBED is a dst whose arithmetic differs from the committed runs' in the last
bits only, or the same dst with --set changing a key by a relative 1e-7 (physics
version 3: run.dt_factor 0.4 -> 0.40000004). The same seed then gives the same random
placement and frictional set but a different trajectory, i.e. an independent-ish
realisation of the same sample's steady state. (Physics version 2 was checked with a build that also reordered
the disks, which changed the frictional set, so its chi_f pulls include
sample-to-sample variation.) Runs of
the family that are pressure controlled, not warm started and at J >= --min-J are
re-run from the resolved configuration in their record.json, in a scratch folder.

Writes OUTPUT/summary.json: per run the committed and new phi, eta (with errors) and
pulls, per J the RMS pull of phi and eta, and the provenance (both dst versions, the
command line).
"""
import argparse
import glob
import json
import math
import os
import statistics
import subprocess
from concurrent.futures import ThreadPoolExecutor
import sys
import tempfile

QUANTITIES = ("phi", "eta", "mu", "chi_f")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--dst", required=True, help="the perturbed dst binary")
    ap.add_argument("--results", default="results")
    ap.add_argument("--output", default="results/error_bars")
    ap.add_argument("--family", default="paper_binary")
    ap.add_argument("--min-J", type=float, default=1e-3)
    ap.add_argument("--max-J", type=float, default=float("inf"))
    ap.add_argument("--jobs", type=int, default=1, help="runs at once (one core each)")
    ap.add_argument("--physics-version", type=int, default=None,
                    help="records of this physics version only (default: the newest present)")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                    help="override passed to dst run (a last-bits perturbation, e.g. run.dt_factor=0.40000004)")
    args = ap.parse_args()

    version = subprocess.run([args.dst, "--version"], capture_output=True, text=True, check=True).stdout.strip()
    records = [(path, json.load(open(path)))
               for path in sorted(glob.glob(os.path.join(args.results, "runs", "*", "record.json")))]
    version_wanted = args.physics_version
    if version_wanted is None:
        version_wanted = max((r.get("physics_version", 0) for _, r in records), default=0)
    picks = []
    for path, r in records:
        if r.get("physics_version") != version_wanted:
            continue
        s = r.get("summary", {})
        if args.family not in r.get("families", []) or r.get("warm_start_from"):
            continue
        if s.get("termination") not in ("completed", "target_error_reached"):
            continue
        if "mode: pressure" not in r["resolved_yaml"] or not args.min_J <= s.get("J", 0) <= args.max_J:
            continue
        picks.append((s["J"], path, r))
    def rerun(pick, tmp):
        J, path, r = pick
        run_id = os.path.basename(os.path.dirname(path))
        yaml_path = os.path.join(tmp, run_id + ".yaml")
        with open(yaml_path, "w") as f:
            f.write(r["resolved_yaml"])
        out = os.path.join(tmp, run_id)
        overrides = [a for kv in args.set for a in ("--set", kv)]
        subprocess.run([args.dst, "run", yaml_path, "-o", out] + overrides, check=True,
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        new = json.load(open(os.path.join(out, "summary.json")))
        old = r["summary"]
        row = {"run_id": run_id, "J": J, "committed_git_describe": r.get("provenance", {}).get("git_describe"),
               "measured_strain_committed": old["strain"] - old["transient_strain"],
               "measured_strain_new": new["strain"] - new["transient_strain"],
               "measured_time_committed": old.get("measured_time"), "measured_time_new": new.get("measured_time")}
        for q in QUANTITIES:
            sigma = math.hypot(old[q + "_err"], new[q + "_err"])
            row[q] = {"committed": old[q], "committed_err": old[q + "_err"], "new": new[q],
                      "new_err": new[q + "_err"], "pull": (new[q] - old[q]) / sigma if sigma > 0 else None,
                      "converged": [old.get(q + "_err_converged"), new.get(q + "_err_converged")]}
        print(f"J = {J:.3g} {run_id}: " + ", ".join(
            f"{q} pull {row[q]['pull']:+.1f}" for q in QUANTITIES if row[q]["pull"] is not None), flush=True)
        return row

    with tempfile.TemporaryDirectory() as tmp:
        with ThreadPoolExecutor(max_workers=max(1, args.jobs)) as pool:
            runs = list(pool.map(lambda p: rerun(p, tmp), sorted(picks, key=lambda p: -p[0])))
    by_J = {}
    for row in runs:
        by_J.setdefault(f"{row['J']:.6g}", []).append(row)
    per_J = []
    for J, rows in sorted(by_J.items(), key=lambda kv: float(kv[0])):
        entry = {"J": float(J), "runs": len(rows),
                 "median_measured_strain": statistics.median(r["measured_strain_committed"] for r in rows),
                 "median_measured_time": (statistics.median(r["measured_time_committed"] for r in rows)
                                          if all(r["measured_time_committed"] is not None for r in rows) else None),
                 # the wall relaxes over ~1000 eta0/P (docs/physics.md), i.e. 1000 J strain
                 "wall_relaxation_strain": 1000 * float(J)}
        for q in QUANTITIES:
            pulls = [r[q]["pull"] for r in rows if r[q]["pull"] is not None]
            entry[q + "_rms_pull"] = math.sqrt(sum(p * p for p in pulls) / len(pulls)) if pulls else None
        per_J.append(entry)
    os.makedirs(args.output, exist_ok=True)
    summary = {"schema": "dst.error_bar_check", "schema_version": 1,
               "command_line": " ".join([os.path.basename(sys.argv[0])] + sys.argv[1:]),
               "perturbed_dst": version, "overrides": args.set, "physics_version": version_wanted,
               "family": args.family, "min_J": args.min_J,
               "max_J": args.max_J if math.isfinite(args.max_J) else None,
               "note": "RMS pull ~1 means the stated standard errors describe run-to-run variation; "
                       ">> 1 means they are too small",
               "per_J": per_J, "runs": runs}
    with open(os.path.join(args.output, "summary.json"), "w") as f:
        json.dump(summary, f, indent=1)
    for e in per_J:
        print(f"J = {e['J']:.3g}: {e['runs']} runs, measured ~{e['median_measured_strain']:.1f} strain "
              f"(wall relaxation ~{e['wall_relaxation_strain']:.3g} strain): RMS pull " +
              ", ".join(f"{q} {e[q + '_rms_pull']:.1f}" for q in QUANTITIES if e[q + "_rms_pull"] is not None))
    return 0


if __name__ == "__main__":
    sys.exit(main())
