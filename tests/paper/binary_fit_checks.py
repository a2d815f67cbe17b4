"""Checks of the fitter run on the committed binary table (issue 6).

    PYTHONPATH=python binary_fit_checks.py DST RESULTS_DIR sanity|exponents   (ctest sets PYTHONPATH)

sanity:    the committed fits/binary.json is what the fitter makes of the committed
           table (every parameter equal to 1e-9 relative: no stale or hand-edited fit);
           phic_f < phic_nf by more than twice their combined error; every fitted
           m > 0 by more than twice its error (holds for our data)
exponents: b_phic, b_k, b_m within value +- 2 err (or +- 25 %) of the paper's 2, 0.4, 2.2
The tolerance is fixed here, before looking at any fit, and is never tuned to data.
An interval that cannot exclude 0 or twice the paper's value (2 err > the paper's
value) does not test the claim and fails as "not informative": a test that cannot
fail is no test. (Added when the fitter's errors began to include the Birge ratio
and b_m's interval became +- 14 wide; it makes the test stricter, never looser.)
"""
import json
import math
import os
import subprocess
import sys
import tempfile

# The paper's values and the rule live with the reader (python/dst_results/paper.py),
# where the report reads them too; ctest puts python/ on PYTHONPATH.
from dst_results.paper import B_EXPONENTS as PAPER, b_verdict  # noqa: E402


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
        if not fit.get("determined"):
            print(f"FAIL: the binary combination fit is not determined: {fit.get('reason')}")
            return 1
        for key, paper in PAPER.items():
            v, e = fit[key]["value"], fit[key]["err"]
            inside, informative, half = b_verdict(v, e, paper)
            ok &= inside and informative
            verdict = ("inside" if inside else "OUTSIDE") + ("" if informative else ", NOT INFORMATIVE (2 err > paper)")
            print(f"{key}: {v:.3f} +- {e:.3f} (method {fit['method']}); paper {paper}: {verdict} +-{half:.3f}")
    print("ok" if ok else "FAIL")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
