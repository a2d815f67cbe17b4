#!/usr/bin/env python3
"""The band's sigma_yy averages to P within its error in every committed
pressure-controlled run of physics version >= 4 (the undrained measured shear:
a gap still relaxing from the drained settle would show here first).

    pressure_balance.py RESULTS_DIR

Exit 0 when every such run passes, 1 on any failure, 77 (skip) while no run of
version >= 4 is committed yet."""
import glob
import json
import math
import os
import sys

# |<sigma_yy>/P - 1| within this many standard errors. The blocking error of a
# run stopped on run.max_time may be a lower bound (not converged), so those get
# the looser of the two limits below as well.
MAX_Z = 4.0
ABS_FLOOR = 0.02  # 2 % of P: below what any table column resolves near jamming


def main(results):
    rows = []
    for path in sorted(glob.glob(os.path.join(results, "runs", "*", "record.json"))):
        r = json.load(open(path))
        s = r.get("summary", {})
        if r.get("physics_version", 0) < 4 or "mode: pressure" not in r.get("resolved_yaml", ""):
            continue
        if s.get("termination") not in ("completed", "target_error_reached"):
            continue
        p, err = s["pressure"], s["pressure_err"]
        dev = abs(p - 1.0)
        ok = math.isfinite(p) and (dev <= MAX_Z * err or dev <= ABS_FLOOR)
        rows.append((ok, r["id"], s.get("J"), p, err, dev / err if err > 0 else math.inf))
    if not rows:
        print(f"SKIP: no committed pressure-controlled run of physics version >= 4 under {results}/runs")
        return 77
    bad = [row for row in rows if not row[0]]
    for ok, rid, J, p, err, z in bad:
        print(f"FAIL {rid} J={J:g}: sigma_yy/P = {p:.4f} +- {err:.4f} ({z:.1f} sigma from 1)")
    zs = sorted(row[5] for row in rows)
    print(f"{len(rows) - len(bad)}/{len(rows)} runs balance P (median |z| {zs[len(zs) // 2]:.2f}, max {zs[-1]:.2f})")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))
