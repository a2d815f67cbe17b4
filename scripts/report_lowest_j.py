"""The report's section on the binary table's lowest J (issue 20): how well its rows are
known, what limits them, and what more strain would cost there. Every number is read
from the binary table, its fit and the committed records; the test that states the
precision goal is tests/paper/lowest_j_precision.py (paper.lowest_j_precision)."""
import math
import os
import statistics

from report_common import dstfig

# The goals of issue 20, stated before the low-J data (the test uses the same 0.002).
MAX_PHI_ERR = 0.002   # a row's phi error, the replica spread included
MAX_PHIC_ERR = 0.002  # a group's phi_c
MAX_M_ERR = 0.05      # a group's m


def _same(a, b):
    return abs(a - b) <= 1e-6 * abs(b)


def _binary_runs(records, J):
    """The paper_binary records at J that finished, with what stopped them."""
    out = []
    for r in records:
        s = r["summary"]
        if "paper_binary" not in r.get("families", []) or not _same(float(s["J"]), J):
            continue
        if s.get("termination") not in ("completed", "target_error_reached"):
            continue
        run = r["config"].get("run", {})
        by_time = s["termination"] == "completed" and s["strain"] < float(run.get("strain", math.inf)) * (1 - 1e-6)
        out.append({"summary": s, "run": run, "by_max_time": by_time, "blocking": r.get("blocking") or {}})
    return out


def strain_needed(run, name):
    """The measured strain from which the run's blocking curve of `name` would count as
    converged by the engine's rule (kMinPlateauBlocks blocks after the level it
    levelled off at; its last level when it never did, then a lower bound): from the
    record's `blocking`, None where the record has none (records of an older dst make)."""
    b = run["blocking"].get(name)
    s = run["summary"]
    if not b or not s.get("samples"):
        return None
    per_sample = (s["strain"] - s["transient_strain"]) / s["samples"]
    return {"strain": b["samples_needed"] * per_sample, "block_strain": b["plateau_block_size"] * per_sample,
            "lower_bound": not b["plateau_found"]}


def blocking_needs_text(J, runs, cpu_per_strain):
    """What φ's convergence rule asks of the runs at J that did not converge, read from
    their records' blocking needs: a sentence, or "" where no such record keeps them."""
    open_runs = [x for x in runs if x["summary"]["phi_err_converged"] != 1]
    needs = [(x, strain_needed(x, "phi")) for x in open_runs]
    needs = [(x, n) for x, n in needs if n]
    if not needs:
        return ""
    strains = [n["strain"] for _, n in needs]
    blocks = [n["block_strain"] for _, n in needs]
    measured = [x["summary"]["measured_time"] * J for x, _ in needs]
    more = sum(max(0.0, n["strain"] - m) for (_, n), m in zip(needs, measured))
    bounds = sum(n["lower_bound"] for _, n in needs)
    return (f" What φ's rule asks there (the records' `blocking`, kept by {len(needs)} of the {len(open_runs)} "
            f"runs whose φ error has not converged): their blocking curves level off at blocks of a median "
            f"{statistics.median(blocks):.2g} strain, and a plateau there counts as converged from a median "
            f"{statistics.median(strains):.3g} strain measured (range {min(strains):.3g}–{max(strains):.3g}"
            + (f"; {bounds} still rising at their last level, so lower bounds" if bounds else "") +
            f") against {statistics.median(measured):.3g} measured: {more:.3g} strain more in all, about "
            f"{more * cpu_per_strain / 3600:.3g} CPU h at their median CPU time per strain, for these runs alone.")


def lowest_j_section(w, R, records, fit, brief):
    path = os.path.join(R, "paper_binary", "table.csv")
    if not os.path.exists(path):
        return
    rows = dstfig.read_table(path)
    if not rows:
        return
    Js = sorted({float(f"{r['J']:.6g}") for r in rows})[:2]
    w("## The lowest J: what limits the precision\n")
    w(f"The goal (issue 20, the test `paper.lowest_j_precision`, stated before the data): every row of the binary "
      f"table at its lowest J known to φ ± {MAX_PHI_ERR} (the replica spread included) with converged blocking "
      f"estimates of φ and η; every group's φc to ± {MAX_PHIC_ERR} and m to ± {MAX_M_ERR}. "
      "A blocking estimate that has not converged (its curve still rising when the run ended) is a lower bound.\n")
    w("| J | N_f | φ | φ error ≤ 0.002 | η rel. error | φ, η errors converged | seeds | measured strain |")
    w("|---|---|---|---|---|---|---|---|")
    for J in Js:
        for r in sorted((r for r in rows if _same(r["J"], J)), key=lambda r: r["frictional_fraction"]):
            conv = f"{'yes' if r['phi_err_converged'] == 1 else 'no'}, {'yes' if r['eta_err_converged'] == 1 else 'no'}"
            w(f"| {J:.3g} | {r['frictional_fraction']:g} | {r['phi']:.4f} ± {r['phi_err']:.4f} | "
              f"{'yes' if r['phi_err'] <= MAX_PHI_ERR else 'no'} | {r['eta_err'] / r['eta']:.3f} | {conv} | "
              f"{int(r['replicas'])} | {r['measured_time'] * J:.2f} |")
    w("")

    lines = []
    for J in Js:
        runs = _binary_runs(records, J)
        if not runs:
            continue
        n = len(runs)
        by_time = sum(x["by_max_time"] for x in runs)
        phi_conv = sum(x["summary"]["phi_err_converged"] == 1 for x in runs)
        eta_conv = sum(x["summary"]["eta_err_converged"] == 1 for x in runs)
        strain = statistics.median(x["summary"]["measured_time"] * J for x in runs)
        cpu_per_strain = statistics.median(x["summary"]["cpu_seconds"] / x["summary"]["strain"] for x in runs)
        row_rows = [r for r in rows if _same(r["J"], J)]
        ok = sum(r["phi_err"] <= MAX_PHI_ERR and r["phi_err_converged"] == 1 and r["eta_err_converged"] == 1
                 for r in row_rows)
        lines.append((J, n, by_time, phi_conv, eta_conv, strain, cpu_per_strain, ok, len(row_rows),
                      blocking_needs_text(J, runs, cpu_per_strain)))
    if lines:
        w("| J | runs | ended at `run.max_time` | φ error converged | η error converged | measured strain (median) "
          "| CPU s per strain (median) | rows meeting the goal |")
        w("|---|---|---|---|---|---|---|---|")
        for J, n, by_time, phi_conv, eta_conv, strain, cps, ok, nrows, _ in lines:
            w(f"| {J:.3g} | {n} | {by_time} | {phi_conv} | {eta_conv} | {strain:.2f} | {cps:.0f} | {ok} of {nrows} |")
        w("")
        J, n, by_time, phi_conv, eta_conv, strain, cps, ok, nrows, needs = lines[0]
        hours_per_strain = n * cps / 3600
        budget_strain = 30 / hours_per_strain if hours_per_strain > 0 else math.inf
        msg = (f"At J = {J:.3g}, {ok} of {nrows} rows meet the goal. {by_time} of its {n} runs ended at "
               f"`run.max_time` after a median {strain:.2f} strain measured, and the φ blocking estimate converged in "
               f"{phi_conv} of them (η: {eta_conv}): the errors there are lower bounds, so the row errors cannot "
               "show the goal met however small they are." + needs)
        if len(lines) > 1:
            J2, n2, _, phi2, eta2, strain2, cps2, _, _, needs2 = lines[1]
            msg += (f" At J = {J2:.3g} runs measured a median {strain2:.2f} strain and converged in {phi2} of {n2} "
                    f"(η: {eta2}): the blocking estimates need several strain there." + needs2)
        msg += (f" Each further strain of the {n} runs at J = {J:.3g} costs {hours_per_strain:.2f} CPU hours "
                f"(their median CPU time per strain); the issue's 30 CPU hours would give each of them "
                f"{budget_strain:.0f} strain more.")
        w(msg + "\n")
        brief.append(f"**Lowest J ({J:.3g}):** {ok} of {nrows} binary rows meet φ ± {MAX_PHI_ERR} with converged "
                     f"errors; runs measured {strain:.2f} strain (φ error converged in {phi_conv} of {n}); one more "
                     f"strain for the row costs {hours_per_strain:.1f} CPU h (see The lowest J).")

    groups = [g for g in (fit or {}).get("groups", []) if g.get("determined")]
    if groups:
        good = [g for g in groups if g["phic"]["err"] <= MAX_PHIC_ERR and g["m"]["err"] <= MAX_M_ERR]
        w(f"Per group (`fits/binary.json`, Eq. 2 over every J of the group, errors scaled by the Birge ratio): "
          f"{len(good)} of {len(groups)} groups have φc to ± {MAX_PHIC_ERR} and m to ± {MAX_M_ERR} "
          "(N_f: " + ", ".join(
              f"{g['group']} φc ± {g['phic']['err']:.4f}, m ± {g['m']['err']:.3f}" for g in groups) + ").\n")
