"""Writes results/README.md from the committed results: every number in it is read
from a fit, table or record here, never typed by hand. The sections live in
report_binary.py (the binary fit and the b exponents), report_clm.py (the CLM runs
against the binary law and the prediction), report_thickening.py (cusps, negative
compressibility, DST at constant phi), report_checks.py (how far the numbers can
be trusted) and report_accuracy.py (explicit Euler's accuracy charts); main() puts
them in order.

    python3 scripts/report.py [--results results]      (or: make report)
"""
import argparse
import glob
import json
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "figures"))
import dstfig  # noqa: E402
from report_checks import (caveats_section, error_bar_section, pressure_balance_section,  # noqa: E402
                           replica_plan_section, rkc_section, seed_replica_pulls, version_change_section)
from report_common import seeds_per_row, table_info  # noqa: E402
from report_binary import binary_fit_section, binary_fit_variants_section  # noqa: E402
from report_clm import (clm_prediction_section, clm_shifted_section, clm_vs_binary_section,  # noqa: E402
                        state_variable_section)
from report_lowest_j import lowest_j_section  # noqa: E402
from report_accuracy import euler_accuracy_section  # noqa: E402
from report_thickening import compressibility_section, constant_phi_section  # noqa: E402


def claims_table(claims):
    """The report's first table: each claim of the paper, our number, the verdict. The
    rules: b's by dst_results.paper.b_interval_verdict (95 % profile intervals of the paper's two-stage
    estimator), data against a model by within_errors_verdict (binomial count within
    2σ), the qualitative claims by whether every series behaves as the paper says."""
    if not claims:
        return []
    rows = ["## The paper's claims and ours\n",
            "Each claim of Dong & Trulsson (arXiv 1701.06934) beside our number and the verdict "
            "(agrees / differs / cannot tell; the rules are in `python/dst_results/paper.py` and the "
            "sections below give the details).\n",
            "| the paper | ours | verdict |", "|---|---|---|"]
    def cell(text):
        return text.replace("|", "\\|")  # a |Δ ln η| inside a cell would end it
    rows += [f"| {cell(claim)} | {cell(ours)} | {verdict} |" for claim, ours, verdict in claims]
    return rows + [""]


def header_section(w, R):
    w("## What is here\n")
    w("| path | what | made by |\n|---|---|---|")
    w("| `runs/<id>/record.json` | one run: resolved config (verbatim YAML), summary with errors, "
      "provenance (git describe, host, time) | `dst make workflows/paper.yaml` |")
    # Counted, not typed: only runs of warm-start families keep one (docs/workflows.md).
    end_states = glob.glob(os.path.join(R, "runs", "*", "end_state.h5"))
    if end_states:
        kb = sum(os.path.getsize(f) for f in end_states) / len(end_states) / 1000
        w(f"| `runs/<id>/end_state.h5` ({len(end_states)} runs) | the final state of a run of a warm-start chain "
          f"({kb:.0f} KB on average): a fresh clone extends the chain from it without running the chain again "
          "(docs/workflows.md, \"Warm starts\") | `dst run`, or `dst make` from a run's `run.h5` |")
    # Tables written since issue 22 are plain CSV with a table.json beside them; older ones
    # carry units and the partial mark in '#' lines (docs/workflows.md, "Tables").
    if os.path.exists(os.path.join(R, "paper_binary", "table.json")):
        w("| `paper_<family>/table.csv` + `table.json` | one row per run of a family, plain CSV (header first); "
          "`table.json` gives each column's unit and description and says whether some runs are not done "
          "yet (`partial`) | `dst make workflows/paper.yaml` or `--no-runs` |")
    else:
        w("| `paper_<family>/table.csv` | one row per run of a family (units in its first line; a "
          "`# partial` line when some runs are not done yet) | `dst make workflows/paper.yaml` or `--no-runs` |")
    w("| `fits/*.json` | fits with errors, solver report, input hash | `dst make workflows/paper.yaml binary_fit` |")
    w("| `figures/paper/*.{png,pdf}` + `manifest.json` | the paper's figures | `make figures` |")
    w("| `README.md` | this report | `make report` |\n")
    w("Regenerate any run: `dst run CONFIG.yaml` with the `resolved_yaml` of its record "
      "(the test `reliability.regenerate_committed` does this for a few runs). Regenerate "
      "every table, fit and figure from the committed records without simulating: `make figures`.\n")


def paper_records(R):
    """The committed records of the paper's families (the accuracy charts have their own
    summaries), each with its resolved configuration parsed as `config`."""
    records = [json.load(open(p)) for p in sorted(glob.glob(os.path.join(R, "runs", "*", "record.json")))]
    records = [r for r in records if any(f.startswith("paper_") for f in r.get("families", []))]
    for r in records:
        r["config"] = dstfig.load_yaml(r["resolved_yaml"])
    return records


def scenes_in_use(records):
    """N, L_x and k_n of the runs, read from their configurations, with the families that
    use each scene (k_n is in units of P under pressure control, of f_cl/d under volume
    control: docs/physics.md)."""
    scenes = {}
    for r in records:
        c = r["config"]
        pressure = c["control"].get("mode") == "pressure"
        scene = (c["system"]["n"], c["system"]["lx"], c["contact"]["kn"], pressure)
        scenes.setdefault(scene, set()).update(f for f in r["families"] if f.startswith("paper_"))
    parts = []
    for (n, lx, kn, pressure), families in sorted(scenes.items(), key=lambda s: (-len(s[1]), s[0])):
        stiffness = f"k_n/P = {kn:g}" if pressure else f"k_n = {kn:g} f_cl/d"
        parts.append(f"N = {n}, Lx = {lx:g}, {stiffness} in {', '.join(sorted(families))}")
    return "; ".join(parts)


def compute_section(w, records, brief):
    # CPU time where the summary has it (cpu_seconds, since 2026-12-15), else the
    # run's wall time (one core per run, so an upper bound on a shared machine).
    with_cpu = [r for r in records if isinstance(r.get("summary", {}).get("cpu_seconds"), (int, float))]
    cpu = sum(r["summary"]["cpu_seconds"] for r in with_cpu)
    wall_only = sum(r.get("wall_seconds", 0) or 0 for r in records if r not in with_cpu)
    w("## Compute\n")
    brief.append(f"**Compute:** {len(records)} runs, {(cpu + wall_only) / 3600:.1f} CPU hours (see Compute).")
    w(f"{len(records)} runs, {(cpu + wall_only) / 3600:.2f} CPU hours in all: "
      f"{len(with_cpu)} runs measured their CPU time ({cpu / 3600:.2f} h), the {len(records) - len(with_cpu)} "
      f"older ones count their wall time ({wall_only / 3600:.2f} h; one core per run, so an upper bound). "
      f"The scenes, from the runs' configurations: {scenes_in_use(records)}.\n")

    # What run.target_rel_error and warm starts save (issue 5): the strain each run
    # measured against its run.strain, and the transient discarded, warm against fresh.
    used = allowed = 0.0
    transients = {"warm": [], "fresh": []}
    for r in records:
        s_ = r.get("summary", {})
        cfg = r["config"]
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
    # Runs made longer by continuation (summary.continued_from): the source's CPU time
    # is inside theirs, and the source itself is no longer a run of any family.
    continued = [r for r in records if r.get("summary", {}).get("continued_from")]
    if continued:
        strain = sum(r["summary"].get("continued_from_strain", 0.0) for r in continued)
        w(f"- runs that went on from a shorter finished run of their state point (a raised `run.max_time`; "
          f"docs/workflows.md, \"Longer runs\"): {len(continued)}, {strain:.0f} strain of them sheared by their "
          "sources, whose CPU time their own includes")
    w("")

    versions = {}
    for r in records:
        v = r.get("provenance", {}).get("git_describe", "?")
        versions[v] = versions.get(v, 0) + 1
    w("Code versions that made the runs (`git describe` of the binary; `-dirty`: built from a "
      "tree with uncommitted changes): "
      + ", ".join(f"{v} ({n})" for v, n in sorted(versions.items())) + ".\n")


def families_section(w, R):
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
    return tables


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
    # The paper's claims, each with our number and the verdict, as a table at the top:
    # (claim, ours, "agrees" | "differs" | "cannot tell"), added by the sections.
    claims = []
    w("# Reproducing Dong & Trulsson with dst\n")
    w("*Generated by `python3 scripts/report.py` (`make report`) from the files in this "
      f"folder at {dstfig.git_describe()}; do not edit by hand.*\n")
    brief_at = len(out)
    header_section(w, R)
    records = paper_records(R)
    compute_section(w, records, brief)
    tables = families_section(w, R)
    fit = binary_fit_section(w, R, brief, claims)
    binary_fit_variants_section(w, R, fit)
    lowest_j_section(w, R, records, fit, brief)
    clm_vs_binary_section(w, tables, fit, brief, claims)
    clm_prediction_section(w, R, tables, fit, brief, claims)
    clm_shifted_section(w, R, records, fit, brief)
    state_variable_section(w, tables, fit)
    compressibility_section(w, R, tables, brief, claims)
    constant_phi_section(w, records, tables, brief, claims)
    error_bar_section(w, R)
    seed_replica_pulls(w, R)
    version_change_section(w, R, brief)
    replica_plan_section(w, R)
    euler_accuracy_section(w, R, brief)
    rkc_section(w, R, brief)
    pressure_balance_section(w, tables)
    caveats_section(w, records, tables)
    if brief:
        out[brief_at:brief_at] = ["## In short\n"] + [f"- {line}" for line in brief] + [""]
    out[brief_at:brief_at] = claims_table(claims)
    open(os.path.join(R, "README.md"), "w").write("\n".join(out) + "\n")
    print(f"wrote {os.path.join(R, 'README.md')}")


if __name__ == "__main__":
    main()
