"""Checks of the fitter run on the committed binary table (issue 6).

    binary_fit_checks.py DST RESULTS_DIR sanity|exponents

sanity:    phic_f < phic_nf and every fitted m > 0 (holds for our data)
exponents: b_phic, b_k, b_m within value +- 2 err (or +- 25 %) of the paper's 2, 0.4, 2.2
The tolerance is fixed here, before looking at any fit, and is never tuned to data.
An interval that cannot exclude 0 or twice the paper's value (2 err > the paper's
value) does not test the claim and fails as "not informative": a test that cannot
fail is no test. (Added when the fitter's errors began to include the Birge ratio
and b_m's interval became +- 14 wide; it makes the test stricter, never looser.)
"""
import json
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
        # phic^f < phic^nf: from the combination fit when determined, else from the
        # fully frictional (chi = 1) and frictionless (chi = 0) groups themselves
        groups = {g["chi"]["value"]: g for g in fit["groups"] if g.get("determined")}
        if fit.get("determined"):
            pf, pnf = fit["phic_f"]["value"], fit["phic_nf"]["value"]
            ok &= fit["m_f"]["value"] > 0 and fit["m_nf"]["value"] > 0
        elif 0.0 in groups and 1.0 in groups:
            pf, pnf = groups[1.0]["phic"]["value"], groups[0.0]["phic"]["value"]
        else:
            print("FAIL: neither the combination nor the chi = 0 and chi = 1 groups are determined")
            return 1
        print(f"phic_f = {pf:.4f}, phic_nf = {pnf:.4f}")
        ok &= pf < pnf
        for g in groups.values():
            print(f"group {g['group']}: m = {g['m']['value']:.3f}")
            ok &= g["m"]["value"] > 0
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
