"""Which state points should get more seed replicas? A Fisher-information estimate
of how much one more run at each point would narrow the two-stage b_m and b_k
intervals of a binary fit (the paper's procedure: Eq. 2 per chi_f group, then
phi_c, k and m each against Eq. 3 with g = chi^b).

    replica_plan.py --table results/paper_binary/table.csv --fit results/fits/binary.json \\
        [--budget-hours 30] [--new-J 3e-5,1e-5] [--new-phi-err 0.002 --new-eta-rel-err 0.05] -o PLAN.json

It is also the `replica_plan` target of workflows/paper.yaml, which `dst make` calls as
a figure script (--results DIR --output DIR --input TABLE --input FIT): the plan is
remade whenever the binary table or its fit changes, into DIR/plan.json.

Stage 1, per group g (parameters phi_c, ln k, m of ln eta = ln k - m ln(phi_c - phi),
at the fit's values): F_g = sum_i J_i J_i^T / s_i^2 with the fitter's effective
variance s_i^2 = (eta_err/eta)^2 + (m/(phi_c - phi))^2 phi_err^2 (docs/fitting.md),
Cov_g = F_g^-1 scaled by the group's error_scale^2 as the fitter scales it.
Stage 2, per quantity q in (k, m): q(chi) = q_f chi^b + q_nf (1 - chi^b) against the
groups' q with var(q_g) from stage 1 (delta method for k = exp(ln k)); var(b_q) =
F^-1[b, b] scaled by the stage-2 error_scale^2.
One more replica at a row of n replicas adds J_i J_i^T / (n s_i^2) to F_g (an
independent run with the single-run variance). A candidate's gain is the relative
fall of var(b_m) and var(b_k); it is ranked by gain per CPU hour (the row's own
runs' mean cost, from their records), and the plan takes the best until the budget
is spent, re-evaluating after each pick (a greedy design). With --new-J, points at
J not yet in the table are candidates too: phi from the group's law at the mu of its
lowest-J row (eta = mu/J), with the errors the paper issue asks for.
Writes PLAN.json: the current intervals, every candidate's gains, the picks, the
intervals the picks would give, and (`uniform_replication`) how many times every
tabled run would have to be repeated, and at what CPU cost, for b_m and b_k to be
determined by the paper test's rule if the misfit scales stayed (an optimistic bound
where the misfit is the model's). A plan, not a result: the runs decide.

The picks as runs: PLAN.json's `points` lists, for each pick, {J, frictional_fraction,
system.seed} with the next unused seed of its (J, frictional_fraction) row in the
family file (--family FILE; default workflows/<the table's family>.yaml of this
checkout): the seeds of the family's values count as used at every row (so a row the
product lacks today does not collide when values grow), those of its points at their
own row, and several picks of one row get consecutive seeds. J and
frictional_fraction take the family's own value where they match one (J within
relative 1e-9, the fraction at the 6 digits a pick's group has), so a point is the same run, and folds into the same table row, as the product
would make it. --points-yaml FILE writes them as the family's `points:` block (its
existing points first), ready to paste (docs/workflows.md, "Extra points").
"""
import argparse
import csv
import json
import math
import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "figures"))
import dstfig  # noqa: E402

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "python"))
from dst_results import paper  # noqa: E402  (the rule for "determined")


def stage1_jacobian(phic, m, phi):
    gap = phic - phi
    return np.array([-m / gap, 1.0, -math.log(gap)])


def effective_sigma2(m, phic, phi, phi_err, eta, eta_err):
    return (eta_err / eta) ** 2 + (m / (phic - phi)) ** 2 * phi_err ** 2


class Design:
    """The Fisher matrices of both stages at the fit's parameter values."""

    def __init__(self, fit, rows):
        self.fit = fit
        self.groups = {}
        for g in fit["groups"]:
            if not g.get("determined"):
                continue
            self.groups[g["group"]] = {
                "chi": g["chi"]["value"], "phic": g["phic"]["value"], "m": g["m"]["value"],
                "log_k": g["log_k"]["value"], "k": g["k"]["value"],
                "scale2": g["solver"]["error_scale"] ** 2, "F": np.zeros((3, 3))}
        self.column = fit.get("group_column", "frictional_fraction")
        for r in rows:
            key = group_key(r[self.column])
            if key in self.groups:
                self.add(key, r["phi"], r["phi_err"], r["eta"], r["eta_err"], 1.0)

    def add(self, key, phi, phi_err, eta, eta_err, weight):
        g = self.groups[key]
        if not (phi < g["phic"]) or not (eta > 0) or not (eta_err > 0):
            return
        j = stage1_jacobian(g["phic"], g["m"], phi)
        g["F"] = g["F"] + weight * np.outer(j, j) / effective_sigma2(g["m"], g["phic"], phi, phi_err, eta, eta_err)

    def with_run(self, c):
        """This design plus one more run at candidate c (the Fisher matrices copied)."""
        trial = Design.__new__(Design)
        trial.fit, trial.column = self.fit, self.column
        trial.groups = {k: dict(v, F=v["F"].copy()) for k, v in self.groups.items()}
        trial.add(c["group"], c["phi"], c["phi_err"], c["eta"], c["eta_err"], 1.0)
        return trial

    def group_variances(self):
        out = {}
        for key, g in self.groups.items():
            try:
                cov = np.linalg.inv(g["F"]) * g["scale2"]
            except np.linalg.LinAlgError:
                continue
            # k = exp(ln k): var(k) = k^2 var(ln k)
            out[key] = {"chi": g["chi"], "k": (g["k"], g["k"] ** 2 * cov[1, 1]), "m": (g["m"], cov[2, 2]),
                        "phic": (g["phic"], cov[0, 0])}
        return out

    def b_variance(self, quantity):
        ts = self.fit["two_stage"][quantity]
        b = ts["b"]["value"]
        qf, qnf = ts["frictional"]["value"], ts["frictionless"]["value"]
        F = np.zeros((3, 3))
        for g in self.group_variances().values():
            chi = g["chi"]
            _, var = g[quantity]
            cb = chi ** b if chi > 0 else 0.0
            dlog = cb * math.log(chi) if chi > 0 else 0.0
            j = np.array([cb, 1.0 - cb, (qf - qnf) * dlog])
            F += np.outer(j, j) / var
        scale2 = ts["solver"]["error_scale"] ** 2
        return float(np.linalg.inv(F)[2, 2] * scale2)


def group_key(value):
    return f"{float(value):g}"


def run_cost_hours(results, row):
    ids = str(row["run_id"]).split(";")
    costs = []
    for rid in ids:
        rec = dstfig.read_json(os.path.join(results, "runs", rid.strip(), "record.json"))
        if rec and isinstance(rec["summary"].get("cpu_seconds"), (int, float)):
            costs.append(rec["summary"]["cpu_seconds"])
        elif rec:
            costs.append(rec.get("wall_seconds", 0.0))
    return (sum(costs) / len(costs) / 3600.0) if costs else float("nan")


def parse_args():
    ap = argparse.ArgumentParser()
    ap.add_argument("--table", help="the binary table (default: the --input that is a table.csv)")
    ap.add_argument("--fit", help="its two-stage fit (default: the --input that is a .json)")
    ap.add_argument("--input", action="append", default=[],
                    help="a workflow target's input (dst make passes the table and the fit this way)")
    ap.add_argument("--results", default=None, help="results folder holding runs/<id>/record.json (default: the table's parent's parent)")
    ap.add_argument("--budget-hours", type=float, default=30.0)
    ap.add_argument("--new-J", default="", help="comma-separated J not yet in the table, as candidates")
    ap.add_argument("--new-phi-err", type=float, default=0.002)
    ap.add_argument("--new-eta-rel-err", type=float, default=0.05)
    ap.add_argument("--new-cost-hours", type=float, default=0.25, help="CPU hours of one new-J run (rkc)")
    ap.add_argument("--max-per-point", type=int, default=4,
                    help="at most this many new runs per state point (the estimate assumes the fit's "
                         "misfit scale stays put, which many more replicas of one point would test)")
    ap.add_argument("--family", default=None,
                    help="the table's family file, whose seeds the picks' points must not reuse (default: "
                         "workflows/<the table's family>.yaml of this checkout; no points without one)")
    ap.add_argument("--points-yaml", default=None, help="also write the picks as a family `points:` block to this file")
    ap.add_argument("-o", "--output", required=True)
    args = ap.parse_args()
    args.table = args.table or next((p for p in args.input if p.endswith(".csv")), None)
    args.fit = args.fit or next((p for p in args.input if p.endswith(".json")), None)
    if not args.table or not args.fit:
        ap.error("give --table and --fit (or, as dst make does, --input TABLE.csv --input FIT.json)")
    return args


def plan_path(output):
    """PLAN.json, or OUTPUT/plan.json when output is a folder (a workflow target's)."""
    if output.endswith(".json"):
        return output
    os.makedirs(output, exist_ok=True)
    return os.path.join(output, "plan.json")


def make_candidates(args, base, rows, results):
    """Every tabled state point of a determined group, and the new-J points the table lacks."""
    candidates = []
    for r in rows:
        key = group_key(r[base.column])
        if key not in base.groups:
            continue
        n = int(r.get("replicas", 1) or 1)
        candidates.append({"group": key, "J": r["J"], "phi": r["phi"], "eta": r["eta"], "new": False,
                           # one more run: the single-run variance is n times the row's
                           "phi_err": r["phi_err"] * math.sqrt(n), "eta_err": r["eta_err"] * math.sqrt(n),
                           "replicas": n, "cost_hours": run_cost_hours(results, r)})
    for J in [float(x) for x in args.new_J.split(",") if x.strip()]:
        for key, g in base.groups.items():
            group_rows = sorted((r for r in rows if group_key(r[base.column]) == key), key=lambda r: r["J"])
            if not group_rows:
                continue
            if any(math.isclose(r["J"], J, rel_tol=1e-6) for r in group_rows):
                continue  # in the table already: a candidate above, with its measured errors
            mu = group_rows[0]["mu"]
            eta = mu / J
            phi = g["phic"] - (g["k"] / eta) ** (1.0 / g["m"])
            candidates.append({"group": key, "J": J, "phi": phi, "eta": eta, "new": True,
                               "phi_err": args.new_phi_err, "eta_err": args.new_eta_rel_err * eta,
                               "replicas": 0, "cost_hours": args.new_cost_hours})
    return candidates


def uniform_replication(base, rows, results, var_now):
    """What would determine b_m and b_k by replicas alone: every tabled run repeated r
    times scales both stages' Fisher matrices by r, so var(b) falls to var_now / r,
    if the misfit scales (the error_scale of each stage, the Birge ratio) stayed. That
    holds where the misfit is noise; where it is the model's (a reduced chi^2 >> 1
    from a law that does not fit), replicas raise the misfit scale as they shrink
    the errors and the b errors do not fall at all: r is the optimistic bound.
    "Determined" is the paper test's rule (python/dst_results/paper.py): a 95 %
    half-width of at most half the paper's value."""
    table_hours = 0.0
    for r in rows:
        if group_key(r[base.column]) in base.groups:
            cost = run_cost_hours(results, r)
            if math.isfinite(cost):
                table_hours += cost * int(r.get("replicas", 1) or 1)
    scales = [math.sqrt(g["scale2"]) for g in base.groups.values()]
    out = {"table_cpu_hours": table_hours, "largest_group_error_scale": max(scales, default=float("nan"))}
    for q in ("m", "k"):
        name = "b_" + q
        target = paper.MAX_HALF_WIDTH * paper.B_EXPONENTS[name] / paper.INTERVAL_SIGMAS
        factor = max(1.0, var_now[q] / target ** 2)
        out[name] = {"target_err": target, "replication_factor": factor,
                     "extra_cpu_hours": (factor - 1.0) * table_hours,
                     "stage2_error_scale": base.fit["two_stage"][q]["solver"]["error_scale"]}
    return out


def gains(design, c):
    trial = design.with_run(c)
    return {q: 1.0 - trial.b_variance(q) / design.b_variance(q) for q in ("m", "k")}, trial


def greedy_plan(base, candidates, budget_hours, max_per_point):
    """Picks the best gain per CPU hour until the budget is spent, re-evaluating after each."""
    picks, spent, design = [], 0.0, base
    pool = [c for c in candidates if math.isfinite(c["cost_hours"]) and c["cost_hours"] > 0]
    while pool:
        scored = []
        for c in pool:
            if sum(1 for p in picks if p["group"] == c["group"] and p["J"] == c["J"]) >= max_per_point:
                continue
            g, trial = gains(design, c)
            scored.append(((g["m"] + g["k"]) / c["cost_hours"], c, g, trial))
        if not scored:
            break
        scored.sort(key=lambda t: -t[0])
        best, c, g, trial = scored[0]
        if best <= 0 or spent + c["cost_hours"] > budget_hours:
            break
        picks.append(dict(c, pick_gain_b_m=g["m"], pick_gain_b_k=g["k"]))
        spent += c["cost_hours"]
        design = trial  # the same point may be picked again: each pick is one more run
    return picks, spent, design


# The picks as extra runs of the family (its `points:`, docs/workflows.md "Extra points").
POINT_KEYS = ("J", "frictional_fraction", "system.seed")


def value_list(node):
    """A family value list as dst expands it: a scalar, a list, or {from, to, points, spacing}."""
    if isinstance(node, list):
        return list(node)
    if isinstance(node, dict):
        lo, hi, n = float(node["from"]), float(node["to"]), int(node["points"])
        log = node.get("spacing") == "log"
        out = []
        for i in range(n):
            t = 0.0 if n == 1 else i / (n - 1)
            v = math.exp(math.log(lo) + t * (math.log(hi) - math.log(lo))) if log else lo + t * (hi - lo)
            out.append(hi if (i == n - 1 and n > 1) else float(f"{v:.12g}"))
        return out
    return [node]


def read_family(path):
    """The J, frictional_fraction and seed values of a family file, and its points."""
    with open(path) as f:
        family = dstfig.load_yaml(f.read())
    values = family.get("values", {})
    missing = [k for k in POINT_KEYS if k not in values]
    if missing:
        raise ValueError(f"{path}: values has no {', '.join(missing)} (a point names every key of values, "
                         f"and the picks give {', '.join(POINT_KEYS)})")
    others = [k for k in values if k not in POINT_KEYS]
    if others:
        raise ValueError(f"{path}: values has {', '.join(others)} besides {', '.join(POINT_KEYS)}: "
                         "which value would a pick's point take there?")
    return {"J": [float(v) for v in value_list(values["J"])],
            "frictional_fraction": [float(v) for v in value_list(values["frictional_fraction"])],
            "seeds": {int(v) for v in value_list(values["system.seed"])},
            "points": list(family.get("points") or [])}


def family_value(value, family_values):
    """The family's own value equal to this one (relative 1e-9), else the value: a point at
    a family J is the product's run, not a neighbour 1e-16 away."""
    for v in family_values:
        if math.isclose(v, value, rel_tol=1e-9, abs_tol=1e-300):
            return v
    return value


def picks_as_points(picks, family):
    """One point per pick, each with the next seed unused at its (J, frictional_fraction) row."""
    used = {}
    for p in family["points"]:
        row = (family_value(float(p["J"]), family["J"]),
               family_value(float(p["frictional_fraction"]), family["frictional_fraction"]))
        used.setdefault(row, set()).add(int(p["system.seed"]))
    points = []
    for pick in picks:
        J = family_value(float(pick["J"]), family["J"])
        # a pick's group is its fraction at 6 digits (group_key): the family's value of that key
        ff = next((v for v in family["frictional_fraction"] if group_key(v) == pick["group"]), float(pick["group"]))
        row_seeds = family["seeds"] | used.setdefault((J, ff), set())
        seed = max(row_seeds, default=0) + 1
        used[(J, ff)].add(seed)
        points.append({"J": J, "frictional_fraction": ff, "system.seed": seed})
    return points


def yaml_number(v):
    """A number as dst and PyYAML both read it: 1.0e-05, not 1e-05 (a string in YAML 1.1)."""
    if float(v).is_integer() and abs(v) < 1e6:
        return str(int(v))  # a seed, or a frictional fraction of 0 or 1, as the family writes it
    text = repr(float(v))
    if "e" in text and "." not in text.split("e")[0]:
        mantissa, exponent = text.split("e")
        text = f"{mantissa}.0e{exponent}"
    return text


def points_yaml(points, family, family_path, plan_path):
    """The family's `points:` block: its existing points, then the picks'."""
    def line(p):
        return "  - {" + ", ".join(f"{k}: {yaml_number(p[k]) if not isinstance(p[k], str) else p[k]}"
                                   for k in POINT_KEYS) + "}\n"
    text = (f"# {len(points)} seed replicas the replica plan picks ({plan_path}), for {family_path}:\n"
            "# replace the family's points: block (if any) with this one; the picks come in the plan's\n"
            "# order, the best gain per CPU hour first.\n"
            "points:   # extra runs beyond the product of values (docs/workflows.md, \"Extra points\")\n")
    text += "".join(line(p) for p in family["points"])
    if family["points"] and points:
        text += "  # the replica plan's picks:\n"
    return text + "".join(line(p) for p in points)


def default_family_path(table):
    """workflows/<the table's family>.yaml of this checkout, if the table names one that exists."""
    with open(table) as f:
        row = next(csv.DictReader(line for line in f if not line.startswith("#")), None)
    if not row or not row.get("family"):
        return None
    path = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "workflows",
                        row["family"] + ".yaml")
    return path if os.path.isfile(path) else None


def main():
    args = parse_args()
    output = plan_path(args.output)
    results = args.results or os.path.dirname(os.path.dirname(os.path.abspath(args.table)))
    fit = json.load(open(args.fit))
    rows = dstfig.read_table(args.table)
    base = Design(fit, rows)
    var0 = {q: base.b_variance(q) for q in ("m", "k")}
    candidates = make_candidates(args, base, rows, results)
    for c in candidates:
        g, _ = gains(base, c)
        c["gain_b_m"], c["gain_b_k"] = g["m"], g["k"]
        c["score_per_cpu_hour"] = (g["m"] + g["k"]) / c["cost_hours"] if c["cost_hours"] > 0 else 0.0
    picks, spent, design = greedy_plan(base, candidates, args.budget_hours, args.max_per_point)
    var1 = {q: design.b_variance(q) for q in ("m", "k")}
    plan = {"schema": "dst.replica_plan", "schema_version": 1, "git_describe": dstfig.git_describe(),
            "table": dstfig.portable_path(args.table), "fit": dstfig.portable_path(args.fit),
            "budget_hours": args.budget_hours, "spent_hours": spent, "max_per_point": args.max_per_point,
            "command": " ".join(["scripts/replica_plan.py"] + [dstfig.portable_path(a) if os.path.exists(a) else a
                                                                  for a in sys.argv[1:]]),
            "b_m": {"value": fit["two_stage"]["m"]["b"]["value"], "err_now": math.sqrt(var0["m"]),
                    "err_fit": fit["two_stage"]["m"]["b"]["err"], "err_after_plan": math.sqrt(var1["m"])},
            "b_k": {"value": fit["two_stage"]["k"]["b"]["value"], "err_now": math.sqrt(var0["k"]),
                    "err_fit": fit["two_stage"]["k"]["b"]["err"], "err_after_plan": math.sqrt(var1["k"])},
            "uniform_replication": uniform_replication(base, rows, results, var0),
            "candidates": sorted(candidates, key=lambda c: -c["score_per_cpu_hour"]),
            "picks": picks}
    family_path = args.family or default_family_path(args.table)
    family = None
    if family_path:
        try:
            family = read_family(family_path)
        except ValueError as e:
            if args.family or args.points_yaml:
                print(f"replica_plan.py: {e}", file=sys.stderr)
                return 2
            print(f"replica_plan.py: no points: {e}", file=sys.stderr)  # the default family does not fit
    if family:
        plan["points_family"] = dstfig.portable_path(family_path)
        plan["points"] = picks_as_points(picks, family)
        if args.points_yaml:
            with open(args.points_yaml, "w") as f:
                f.write(points_yaml(plan["points"], family, plan["points_family"], dstfig.portable_path(output)))
    elif args.points_yaml:
        print("replica_plan.py: no family file (--family) to take the used seeds from", file=sys.stderr)
        return 2
    with open(output, "w") as f:
        json.dump(plan, f, indent=1)
    print(f"replica plan: {len(picks)} runs, {spent:.1f} CPU h; b_m err {math.sqrt(var0['m']):.3g} -> "
          f"{math.sqrt(var1['m']):.3g} (fit reports {plan['b_m']['err_fit']:.3g}); b_k err "
          f"{math.sqrt(var0['k']):.3g} -> {math.sqrt(var1['k']):.3g} (fit reports {plan['b_k']['err_fit']:.3g})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
