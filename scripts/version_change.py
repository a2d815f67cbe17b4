"""What a physics-version change did, kept for the report after the old records go.

docs/workflows.md ("Changing the physics version", step 3) removes the old version's
run folders once every family is re-run; git history keeps them. The report's
section on the change (scripts/report_checks.py, version_change_section) pairs each
new run with the old run of the same state point and seed, so it needs the old
summaries. This script reads them, from the results folder or from a commit that
still has them, and writes results/version_change/v<old>_to_v<new>.json:

- `old_summaries`: per old pressure-controlled paper run, its paper families, its resolved
  config without the keys that differ between the versions by construction, and the
  summary values the section compares (phi, eta, mu, chi_f with their errors);
- `binary_fit`: the binary fit (`dst fit binary`, today's fitter) of the old
  paper_binary table and of the new one, both cut to the old table's J range, so
  that the b exponents are compared like with like; with each fit's `laws`
  (phic, k, m of chi), from which the report computes the CLM runs' excess over the
  binary law, old CLM runs against the old law and new against the new.

    python3 scripts/version_change.py --old-commit REV [--binary-table-commit REV2] [--dst build/dst]

REV is a commit whose results/runs still hold the old records (default: read them
from the results folder itself); REV2 is the last commit whose
results/paper_binary/table.csv was made of old-version runs. The file records the
command, both commits and the code version, so it is regenerable from git history.
"""
import argparse
import csv
import json
import os
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "figures"))
import dstfig  # noqa: E402

# Keys that differ between physics versions 3 and 4 by construction, not by state point:
# v3 had control.drained, v4 has run.undrained_settle_time and the rkc keys.
VERSION_KEYS = (("control", "drained"), ("run", "undrained_settle_time"), ("run", "rkc_stages"),
                ("run", "rkc_damping"))
QUANTITIES = ("phi", "eta", "mu", "chi_f")
DONE = ("completed", "target_error_reached")


def state_point_key(rec):
    """(paper families, config, key) of a finished pressure-controlled paper run, else None. The
    key is the resolved config without the version's own keys and without the warm start, as
    JSON: two records of one family with one key are the same run made at two physics versions
    (a state point two families share, e.g. clm_pd and clm_gd, is run once per family,
    warm-started along each family's chain)."""
    if not rec or rec.get("summary", {}).get("termination") not in DONE:
        return None
    fams = [f for f in rec.get("families", []) if f.startswith("paper_")]
    if not fams:
        return None
    cfg = dstfig.load_yaml(rec["resolved_yaml"])
    if cfg["control"]["mode"] != "pressure":
        return None
    for section, key in VERSION_KEYS:
        cfg.get(section, {}).pop(key, None)
    cfg.pop("initial", None)
    return fams, cfg, json.dumps(cfg, sort_keys=True)


def compared_summary(summary):
    """The summary values the version comparison reads."""
    return {k: summary[k] for q in QUANTITIES for k in (q, q + "_err") if k in summary}


def records_in_folder(results):
    for name in sorted(os.listdir(os.path.join(results, "runs"))):
        rec = dstfig.read_json(os.path.join(results, "runs", name, "record.json"))
        if rec:
            yield rec


def git(repo, *args, **kw):
    return subprocess.run(["git", "-C", repo, *args], check=True, capture_output=True, **kw).stdout


def records_at_commit(repo, rev):
    """Every results/runs/*/record.json of commit rev, read in one `git cat-file --batch`."""
    names = [n for n in git(repo, "ls-tree", "-r", "--name-only", rev, "--", "results/runs").decode().split("\n")
             if n.endswith("/record.json")]
    out = git(repo, "cat-file", "--batch", input="".join(f"{rev}:{n}\n" for n in names).encode())
    pos = 0
    for _ in names:
        header_end = out.index(b"\n", pos)
        size = int(out[pos:header_end].split()[2])
        yield json.loads(out[header_end + 1:header_end + 1 + size])
        pos = header_end + 1 + size + 1


def old_summaries(records, old_version):
    rows = []
    for rec in records:
        if rec.get("physics_version") != old_version:
            continue
        point = state_point_key(rec)
        if point:
            fams, _, key = point
            rows.append({"id": rec["id"], "families": fams, "key": key, "summary": compared_summary(rec["summary"])})
    return sorted(rows, key=lambda r: r["id"])


def read_rows(path):
    with open(path) as f:
        lines = [line for line in f if not line.startswith("#")]
    reader = csv.DictReader(lines)
    return reader.fieldnames, list(reader)


def fit_binary(dst, fieldnames, rows, min_J, work, name):
    """`dst fit binary` of the rows with J >= min_J; the fit's b exponents, as the report quotes them."""
    kept = [r for r in rows if float(r["J"]) >= min_J * (1 - 1e-9)]
    path = os.path.join(work, name + ".csv")
    with open(path, "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=fieldnames)
        writer.writeheader()
        writer.writerows(kept)
    out = os.path.join(work, name + ".json")
    cmd = [dst, "fit", "binary", path, "-o", out, "--allow-undetermined"]
    subprocess.run(cmd, check=True, capture_output=True)
    fit = dstfig.read_json(out)
    two_stage = {}
    for q in ("phic", "k", "m"):
        law = fit.get("two_stage", {}).get(q, {})
        two_stage["b_" + q] = ({"value": law["b"]["value"], "err": law["b"]["err"],
                                "profile_95": law.get("b_profile_95")} if law.get("determined")
                               else {"determined": False, "reason": law.get("reason", "")})
    joint = {k: fit.get(k) for k in ("b_phic", "b_k", "b_m")}
    # The laws without their covariance: enough for Eq. 4 (dstfig.eta_model).
    laws = {q: fit["laws"][q] for q in ("phic", "k", "m") if isinstance((fit.get("laws") or {}).get(q), dict)}
    return {"rows": len(kept), "laws": laws,
            "two_stage": two_stage, "joint": joint, "joint_reduced_chi2": fit.get("reduced_chi2"),
            "fitter_git_describe": fit.get("git_describe")}


def binary_fit_change(repo, results, rev, dst):
    """The old and the new paper_binary table fitted alike, on the old table's J range."""
    old_text = git(repo, "show", f"{rev}:results/paper_binary/table.csv").decode()
    with tempfile.TemporaryDirectory() as work:
        old_path = os.path.join(work, "old_table.csv")
        with open(old_path, "w") as f:
            f.write(old_text)
        old_fields, old_rows = read_rows(old_path)
        new_fields, new_rows = read_rows(os.path.join(results, "paper_binary", "table.csv"))
        min_J = min(float(r["J"]) for r in old_rows)
        return {"min_J": min_J, "old_table": f"{rev}:results/paper_binary/table.csv",
                "old": fit_binary(dst, old_fields, old_rows, min_J, work, "old"),
                "new": fit_binary(dst, new_fields, new_rows, min_J, work, "new")}


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--results", default="results")
    ap.add_argument("--old-version", type=int, default=3)
    ap.add_argument("--new-version", type=int, default=4)
    ap.add_argument("--old-commit", help="a commit whose results/runs hold the old records (default: the folder)")
    ap.add_argument("--binary-table-commit", help="the last commit whose paper_binary table is of the old version")
    ap.add_argument("--dst", default=os.path.join("build", "dst"))
    args = ap.parse_args()
    repo = os.path.dirname(os.path.abspath(os.path.join(args.results, ".")))
    records = records_at_commit(repo, args.old_commit) if args.old_commit else records_in_folder(args.results)
    doc = {"schema": "dst.version_change", "schema_version": 1,
           "old_version": args.old_version, "new_version": args.new_version,
           "command": " ".join(["python3", "scripts/version_change.py"] + sys.argv[1:]),
           "git_describe": dstfig.git_describe(),
           "old_records_from": (git(repo, "rev-parse", args.old_commit).decode().strip()
                                if args.old_commit else "the results folder"),
           "old_summaries": old_summaries(records, args.old_version)}
    if not doc["old_summaries"]:
        sys.exit(f"version_change.py: no finished pressure-controlled paper record of physics version "
                 f"{args.old_version} in {doc['old_records_from']}")
    if args.binary_table_commit:
        doc["binary_fit"] = binary_fit_change(repo, args.results, args.binary_table_commit, args.dst)
    out_dir = os.path.join(args.results, "version_change")
    os.makedirs(out_dir, exist_ok=True)
    out = os.path.join(out_dir, f"v{args.old_version}_to_v{args.new_version}.json")
    tmp = out + ".tmp"
    with open(tmp, "w") as f:
        json.dump(doc, f, indent=1, sort_keys=True)
        f.write("\n")
    os.replace(tmp, out)
    print(f"wrote {out}: {len(doc['old_summaries'])} old summaries"
          + (f", binary fits on J >= {doc['binary_fit']['min_J']:g}" if "binary_fit" in doc else ""))


if __name__ == "__main__":
    main()
