"""The binary table's lowest-J rows are known well enough to fit near jamming (issue 20):
every row at the table's lowest J has a phi error (the replica spread included, as the
table combines seeds) of at most 0.002, and both blocking estimates converged
(phi_err_converged and eta_err_converged: a row of replicas counts as converged only
when every replica's did). Stated before the J < 1e-4 runs exist; label `paper`,
kept out of CI while it fails, never tuned to the data.

    PYTHONPATH=python lowest_j_precision.py RESULTS_DIR
"""
import os
import sys

from dst_results import read_rows

MAX_PHI_ERR = 0.002


def main():
    table = os.path.join(sys.argv[1], "paper_binary", "table.csv")
    if not os.path.exists(table):
        print(f"SKIP: {table} is not committed yet")
        return 77
    rows = [r for r in read_rows(table) if r.get("termination") in ("completed", "target_error_reached")]
    if not rows:
        print(f"FAIL: {table} has no completed row")
        return 1
    lowest = min(float(r["J"]) for r in rows)
    ok = True
    for r in sorted((r for r in rows if float(r["J"]) <= lowest * (1 + 1e-9)), key=lambda r: float(r["frictional_fraction"])):
        phi_err = float(r["phi_err"])
        converged = float(r["phi_err_converged"]) == 1 and float(r["eta_err_converged"]) == 1
        good = phi_err <= MAX_PHI_ERR and converged
        ok &= good
        print(f"J = {lowest:.3g}, N_f = {float(r['frictional_fraction']):g}: phi_err = {phi_err:.4f} "
              f"(≤ {MAX_PHI_ERR}: {'yes' if phi_err <= MAX_PHI_ERR else 'NO'}), errors converged: "
              f"{'yes' if converged else 'NO'}, replicas {r.get('replicas')}")
    print("ok" if ok else "FAIL")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
