#!/usr/bin/env python3
"""The replica planner's Fisher reconstruction is the fitter's: from the committed
binary table and fit, scripts/replica_plan.py's b_m and b_k errors before any new
run must equal the two-stage errors the fitter reports (within 2 %), and every pick
must narrow the intervals. A change to the fitter's weighting or error scaling that
the planner does not follow fails here. The picks as points of the binary family
(plan.json's points, --points-yaml) are one per pick, at seeds the family does not
use, and with the block pasted into the family `dst check` accepts it (DST given).
    replica_plan_check.py PYTHON SOURCE_DIR [DST]"""
import json
import os
import subprocess
import sys
import tempfile

python, src = sys.argv[1], sys.argv[2]
dst = sys.argv[3] if len(sys.argv) > 3 else None
family_file = os.path.join(src, "workflows", "paper_binary.yaml")
bad = []
with tempfile.TemporaryDirectory() as work:
    out = os.path.join(work, "plan.json")
    block = os.path.join(work, "points.yaml")
    subprocess.run([python, os.path.join(src, "scripts", "replica_plan.py"),
                    "--table", os.path.join(src, "results", "paper_binary", "table.csv"),
                    "--fit", os.path.join(src, "results", "fits", "binary.json"),
                    "--results", os.path.join(src, "results"), "--budget-hours", "5", "-o", out,
                    "--family", family_file, "--points-yaml", block], check=True)
    plan = json.load(open(out))
    points = plan.get("points", [])
    if len(points) != len(plan["picks"]):
        bad.append(f"{len(points)} points for {len(plan['picks'])} picks")
    for p, k in zip(points, plan["picks"]):
        if abs(p["J"] / k["J"] - 1) > 1e-9 or float(k["group"]) != p["frictional_fraction"] or p["system.seed"] < 3:
            bad.append(f"point {p} for pick at J = {k['J']}, group {k['group']} (seeds 1 and 2 are the family's)")
    if len({(p["J"], p["frictional_fraction"], p["system.seed"]) for p in points}) != len(points):
        bad.append("two points are the same run")
    if dst:
        # The block pasted into the family: dst accepts it (no point repeats a run).
        pasted = os.path.join(work, "paper_binary.yaml")
        with open(pasted, "w") as f:
            f.write(open(family_file).read() + "\n" + open(block).read())
        check = subprocess.run([dst, "check", pasted], capture_output=True, text=True)
        if check.returncode != 0:
            bad.append(f"dst check of the family with the points block: {check.stderr.strip()}")
    # As the workflow's replica_plan target calls it: inputs, an output folder, and a
    # new J the table already has (1e-3: not a new candidate) beside one it lacks.
    folder = os.path.join(work, "replica_plan")
    subprocess.run([python, os.path.join(src, "scripts", "replica_plan.py"), "--results", os.path.join(src, "results"),
                    "--output", folder, "--input", os.path.join(src, "results", "paper_binary", "table.csv"),
                    "--input", os.path.join(src, "results", "fits", "binary.json"),
                    "--new-J", "1e-3,1e-7", "--budget-hours", "5"], check=True)
    target_plan = json.load(open(os.path.join(folder, "plan.json")))
if not str(target_plan.get("points_family", "")).endswith(os.path.join("workflows", "paper_binary.yaml")):
    bad.append(f"target form: points from {target_plan.get('points_family')}, expected workflows/paper_binary.yaml")
for q in ("b_m", "b_k"):
    now, fit = plan[q]["err_now"], plan[q]["err_fit"]
    if abs(now / fit - 1) > 0.02:
        bad.append(f"{q}: planner's error {now:.4g} vs the fit's {fit:.4g}")
    if not plan[q]["err_after_plan"] < now:
        bad.append(f"{q}: the plan does not narrow the interval ({now:.4g} -> {plan[q]['err_after_plan']:.4g})")
# What replicas alone would take: every tabled run repeated r times multiplies every
# group's stage-1 Fisher matrix by r; the planner's r must bring each b error to its
# target (the paper test's half-width rule), checked on an independently scaled design.
sys.path.insert(0, os.path.join(src, "scripts"))
import replica_plan  # noqa: E402
table = os.path.join(src, "results", "paper_binary", "table.csv")
base = replica_plan.Design(json.load(open(os.path.join(src, "results", "fits", "binary.json"))),
                           replica_plan.dstfig.read_table(table))
uniform = plan.get("uniform_replication", {})
for q in ("m", "k"):
    entry = uniform.get("b_" + q)
    if not entry:
        bad.append(f"no uniform_replication entry for b_{q}")
        continue
    scaled = replica_plan.Design.__new__(replica_plan.Design)
    scaled.fit, scaled.column = base.fit, base.column
    scaled.groups = {k: dict(v, F=v["F"] * entry["replication_factor"]) for k, v in base.groups.items()}
    err = scaled.b_variance(q) ** 0.5
    expected = entry["target_err"] if entry["replication_factor"] > 1 else plan["b_" + q]["err_now"]
    if abs(err / expected - 1) > 1e-6:
        bad.append(f"b_{q}: r = {entry['replication_factor']:.4g} gives error {err:.4g}, not {expected:.4g}")
    if not entry["extra_cpu_hours"] >= 0 or (entry["replication_factor"] > 1) != (entry["extra_cpu_hours"] > 0):
        bad.append(f"b_{q}: extra CPU hours {entry['extra_cpu_hours']} for r = {entry['replication_factor']}")
new_J = sorted({c["J"] for c in target_plan["candidates"] if c["new"]})
if new_J != [1e-7]:
    bad.append(f"target form: new candidates at J = {new_J}, expected only 1e-7 (1e-3 is in the table)")
if target_plan["b_m"]["err_now"] != plan["b_m"]["err_now"]:
    bad.append("target form: another b_m error before any run than the --table/--fit form")
if not plan["picks"]:
    bad.append("no pick within 5 CPU hours")
for line in bad:
    print("FAIL " + line)
print("replica plan reproduces the fit's two-stage errors" if not bad else "")
sys.exit(1 if bad else 0)
