"""Checks of the fitter run on the committed binary table (issue 6).

    PYTHONPATH=python binary_fit_checks.py DST RESULTS_DIR sanity|exponents   (ctest sets PYTHONPATH)

sanity:    the committed fits/binary.json is what the fitter makes of the committed
           table (every parameter equal to 1e-9 relative: no stale or hand-edited fit);
           phic_f < phic_nf by more than twice their combined error; every fitted
           m > 0 by more than twice its error (holds for our data)
exponents: the paper's estimator (the two-stage fit: Eq. 2 per chi_f group, then
           Eq. 3 for phic, k and m) gives b_phic, b_k and b_m whose 95 % intervals
           contain the paper's 2, 0.4 and 2.2 and are at most 50 % of that value wide
           on each side; a wider interval fails as "cannot tell", never passes.
The rule (python/dst_results/paper.py, b_interval_verdict, on the profile interval b_interval) was fixed before the low-J data
existed (issue 20) and is never tuned to data; the report states its verdicts.
"""
import json
import math
import os
import subprocess
import sys
import tempfile

# The paper's values and the rule live with the reader (python/dst_results/paper.py),
# where the report reads them too; ctest puts python/ on PYTHONPATH.
from dst_results.paper import B_EXPONENTS as PAPER, b_interval, b_interval_verdict  # noqa: E402


def main():
    dst, results, mode = sys.argv[1:4]
    table = os.path.join(results, "paper_binary", "table.csv")
    if not os.path.exists(table):
        print(f"SKIP: {table} is not committed yet")
        return 77
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "fit.json")
        # the same arguments as the binary_fit target of workflows/paper.yaml
        subprocess.run([dst, "fit", "binary", table, "-o", out, "--allow-undetermined"], check=True)
        fit = json.load(open(out))
    ok = True
    if mode == "sanity":
        committed_path = os.path.join(results, "fits", "binary.json")
        committed = json.load(open(committed_path)) if os.path.exists(committed_path) else None
        if committed is None:
            print(f"FAIL: {committed_path} is missing while the table is committed")
            return 1
        for key in ("b_phic", "b_k", "b_m", "phic_f", "phic_nf", "k_f", "k_nf", "m_f", "m_nf"):
            a, b = (committed.get(key) or {}).get("value"), (fit.get(key) or {}).get("value")
            same = a == b or (a is not None and b is not None and abs(a - b) <= 1e-9 * max(abs(a), abs(b)))
            if not same:
                print(f"FAIL: {key}: committed {a}, the fitter now gives {b} (re-run the binary_fit target)")
                ok = False
        # phic^f < phic^nf: from the combination fit when determined, else from the
        # fully frictional (chi = 1) and frictionless (chi = 0) groups themselves
        groups = {g["chi"]["value"]: g for g in fit["groups"] if g.get("determined")}
        if fit.get("determined"):
            pf, pnf = fit["phic_f"], fit["phic_nf"]
            for key in ("m_f", "m_nf"):
                m = fit[key]
                print(f"{key} = {m['value']:.3f} ± {m['err']:.3f}")
                ok &= m["value"] > 2 * m["err"]
        elif 0.0 in groups and 1.0 in groups:
            pf, pnf = groups[1.0]["phic"], groups[0.0]["phic"]
        else:
            print("FAIL: neither the combination nor the chi = 0 and chi = 1 groups are determined")
            return 1
        gap_err = math.hypot(pf["err"], pnf["err"])
        print(f"phic_f = {pf['value']:.4f} ± {pf['err']:.4f}, phic_nf = {pnf['value']:.4f} ± {pnf['err']:.4f}")
        ok &= pnf["value"] - pf["value"] > 2 * gap_err
        for g in groups.values():
            print(f"group {g['group']}: m = {g['m']['value']:.3f} ± {g['m']['err']:.3f}")
            ok &= g["m"]["value"] > 2 * g["m"]["err"]
    else:
        two_stage = fit.get("two_stage", {})
        for key, paper in PAPER.items():
            law = two_stage.get(key[2:], {})
            if not law.get("determined"):
                print(f"{key}: the two-stage fit of {key[2:]} is not determined: {law.get('reason')}")
                ok = False
                continue
            v, e = law["b"]["value"], law["b"]["err"]
            low, high, kind = b_interval(law)
            verdict, low, high = b_interval_verdict(low, high, paper)
            ok &= verdict == "agrees"
            joint = fit.get(key) or {}
            ends = f"[{'-inf' if low is None else f'{low:.3f}'}, {'inf' if high is None else f'{high:.3f}'}]"
            print(f"{key}: two-stage {v:.3f} ± {e:.3f}, 95 % {ends} ({kind}); paper {paper}: {verdict}"
                  + (f" (joint fit, beside it: {joint['value']:.3f} ± {joint['err']:.3f})"
                     if joint.get("value") is not None else ""))
    print("ok" if ok else "FAIL")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
