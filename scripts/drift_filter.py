"""Which finished physics-version-3 records would the drift test of the target stop
(HalvesDriftZ < 2 for eta and phi, TargetErrorReached in engine/src/sampler.cpp) have kept running?

A stricter stop rule changes only runs that stopped on the target while a half
differed by >= 2 standard errors: a run the old rule kept going is kept going by the
new one, and at the check where the old rule stopped, the series is the record's.
This recomputes the test from each record's run.h5 (Python ports of MSER-5, blocking
and the split test, in the engine's summation order) and lists the records to
recompute (margin: z >= 1.5). Used once, when the test was added mid-compute.

    drift_filter.py RESULTS_DIR [--delete]
"""
import glob, json, math, os, shutil, sys
import h5py


def block_average(x):
    n = len(x)
    if n == 0:
        return float("nan"), math.inf
    value = 0.0
    for v in x:
        value += v
    value /= n
    if n < 4:
        return value, math.inf
    blocks = list(x)
    se, se_err = [], []
    while len(blocks) >= 4:
        m = float(len(blocks))
        mean = 0.0
        for b in blocks:
            mean += b
        mean /= m
        var = 0.0
        for b in blocks:
            var += (b - mean) * (b - mean)
        var /= (m - 1.0)
        s = math.sqrt(var / m)
        se.append(s)
        se_err.append(s / math.sqrt(2.0 * (m - 1.0)))
        blocks = [0.5 * (blocks[2 * k] + blocks[2 * k + 1]) for k in range(len(blocks) // 2)]
    plateau = len(se) - 1
    for l in range(len(se) - 1):
        if se[l + 1] - se[l] <= se_err[l]:
            plateau = l
            break
    err = se[plateau]
    for l in range(len(se)):
        if (n >> l) >= 16:
            err = max(err, se[l])
    return value, err


def mser5(x):
    nb = len(x) // 5
    if nb < 4:
        return 0
    b = []
    for k in range(nb):
        s = 0.0
        for q in range(5):
            s += x[k * 5 + q]
        b.append(s / 5)
    s1 = [0.0] * (nb + 1)
    s2 = [0.0] * (nb + 1)
    for k in range(nb - 1, -1, -1):
        s1[k] = s1[k + 1] + b[k]
        s2[k] = s2[k + 1] + b[k] * b[k]
    best, best_d = math.inf, 0
    for d in range(nb // 2 + 1):
        m = float(nb - d)
        mean = s1[d] / m
        ss = max(0.0, s2[d] - m * mean * mean)
        v = ss / (m * m)
        if v < best:
            best, best_d = v, d
    return best_d * 5


def drift_z(x):
    if len(x) < 8:
        return math.inf
    h = len(x) // 2
    a, ea = block_average(x[:h])
    b, eb = block_average(x[h:])
    sigma = math.hypot(ea, eb)
    return abs(a - b) / sigma if sigma > 0 else (math.inf if a != b else 0.0)


def main():
    results = sys.argv[1]
    delete = "--delete" in sys.argv
    for path in sorted(glob.glob(os.path.join(results, "runs", "*", "record.json"))):
        r = json.load(open(path))
        if r.get("physics_version") != 3 or r["summary"].get("termination") != "target_error_reached":
            continue
        if "phi_drift_z" in r["summary"]:
            continue  # made by the code with the test: its stop already passed it
        folder = os.path.dirname(path)
        with h5py.File(os.path.join(folder, "run.h5")) as h:
            series = {q: list(h[f"/observables/{q}/value"][:]) for q in ("eta", "phi", "chi_f")}
        first = max(mser5(series[q]) for q in ("eta", "phi", "chi_f"))
        z = {q: drift_z(series[q][first:]) for q in ("eta", "phi")}
        redo = max(z.values()) >= 1.5
        print(f"{os.path.basename(folder)} J={r['summary']['J']:.3g} {r['families'][0]}: "
              f"z_eta {z['eta']:.2f} z_phi {z['phi']:.2f}{'  REDO' if redo else ''}")
        if redo and delete:
            shutil.rmtree(folder)
    return 0


if __name__ == "__main__":
    sys.exit(main())
