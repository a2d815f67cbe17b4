"""The D-family prediction against the two CLM protocols (issue 6).

    d_family_checks.py DST RESULTS_DIR mapping|data

Eq. D: D = (f_cl/(P d)) (J/J0)^alpha. alpha = 0 is the constant f_cl/(P d) protocol
(D = f_cl/(P d)); alpha = -1 is the constant f_cl/(gammadot eta0 d) protocol
(D = J0 f_cl/(gammadot eta0 d)).

mapping: `dst predict --protocol d_family` at alpha = 0 and -1 gives the same curves
         as `--protocol const_fcl_pd` and `const_fcl_gd` (relative 1e-9): the family
         encodes both protocols exactly.
data:    the D-family predictions at alpha = 0 and -1 against every committed CLM
         run of paper_clm_pd and paper_clm_gd. A point agrees when
         |ln eta_data - ln eta_pred| <= 2 sqrt(sigma_ln(eta_data)^2 + sigma_ln(eta_pred)^2),
         sigma_ln(eta_pred) the prediction's own band (ln_eta_err of `dst predict`,
         a parametric bootstrap over the fit covariances). With honest errors a
         point agrees with probability 0.9545, so the check passes when the number
         that agree is at least the 1 % quantile of Binomial(n, 0.9545): a model that
         describes the data fails it once in a hundred times. The rule is fixed
         from statistics alone and never tuned to the data. Points where more than
         15.87 % of the drawn models jam (an unbounded band) test nothing and are
         left out.
Both need results/fits/clm.json (a CLM fit on determined binary laws); without it
they are skipped (exit 77).
"""
import csv
import json
import math
import os
import subprocess
import sys
import tempfile

import dstfig  # noqa: E402  (scripts/figures is on PYTHONPATH: tests/CMakeLists.txt)
from dst_results.paper import WITHIN_2SIGMA, WITHIN_QUANTILE, binomial_quantile  # noqa: E402  (curve_at: the same interpolation the report uses)

J0 = 1e-3


def read_rows(path):
    with open(path) as f:
        return [r for r in csv.DictReader(line for line in f if not line.startswith("#"))]


def predict(dst, fit, out, *args):
    subprocess.run([dst, "predict", fit, "-o", out, *args], check=True, stdout=subprocess.DEVNULL)
    return [{k: float(v) if k != "curve" else v for k, v in r.items()} for r in read_rows(out)]


def main():
    dst, results, mode = sys.argv[1:4]
    fit = os.path.join(results, "fits", "clm.json")
    if not os.path.exists(fit) or not json.load(open(fit)).get("determined", False):
        print(f"SKIP: {fit} is missing or not determined (it needs determined binary laws)")
        return 77
    ok = True
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "c.csv")
        if mode == "mapping":
            for value in (0.1, 1.0):
                a = predict(dst, fit, out, "--protocol", "d_family", "--alpha", "0", "--D", str(value), "--J0", str(J0))
                b = predict(dst, fit, out, "--protocol", "const_fcl_pd", "--fcl", str(value))
                ok &= same_curves(a, b, f"alpha = 0, D = {value} vs f_cl/(P d) = {value}")
            for fcl_gd in (100.0, 1000.0):
                a = predict(dst, fit, out, "--protocol", "d_family", "--alpha", "-1", "--D", str(fcl_gd * J0),
                            "--J0", str(J0))
                b = predict(dst, fit, out, "--protocol", "const_fcl_gd", "--fcl-gd", str(fcl_gd))
                ok &= same_curves(a, b, f"alpha = -1, D = {fcl_gd * J0:g} vs f_cl/(gammadot eta0 d) = {fcl_gd:g}")
        else:
            checked = agreed = untestable = 0
            worst = 0.0
            for family, alpha, column, to_D in (("paper_clm_pd", "0", "fcl", lambda v: v),
                                                ("paper_clm_gd", "-1", "fcl_gd", lambda v: v * J0)):
                table = os.path.join(results, family, "table.csv")
                if not os.path.exists(table):
                    continue
                rows = [r for r in read_rows(table) if r["termination"] in ("completed", "target_error_reached")]
                for value in sorted({float(f"{float(r[column]):.6g}") for r in rows}):
                    curve = predict(dst, fit, out, "--protocol", "d_family", "--alpha", alpha, "--D", repr(to_D(value)),
                                    "--J0", str(J0), "--J-min", "5e-5", "--J-max", "0.2")
                    for r in rows:
                        if float(f"{float(r[column]):.6g}") != value:
                            continue
                        at = dstfig.curve_at(curve, float(r["J"]))
                        eta, err = float(r["eta"]), float(r["eta_err"])
                        if at is None or eta <= 0:
                            continue
                        pred, pred_err = at["ln_eta"], at["ln_eta_sigma"]
                        if not math.isfinite(pred_err):
                            untestable += 1  # drawn models jam here: the prediction says nothing
                            continue
                        d = abs(math.log(eta) - pred)
                        tol = 2 * math.sqrt((err / eta) ** 2 + pred_err**2)
                        checked += 1
                        agreed += d <= tol
                        worst = max(worst, d)
                        if d > tol:
                            print(f"{family} {column} = {value:g}, J = {float(r['J']):.3g}: |d ln eta| = {d:.3f} > {tol:.3f}")
            need = binomial_quantile(checked, WITHIN_2SIGMA, WITHIN_QUANTILE)
            print(f"{agreed}/{checked} CLM points agree with the D-family prediction within 2 sigma (data and "
                  f"prediction band; need {need}; worst |d ln eta| = {worst:.3f}); {untestable} more where the "
                  "band is unbounded (drawn models jam) are not counted")
            ok = checked > 0 and agreed >= need
    print("ok" if ok else "FAIL")
    return 0 if ok else 1


def same_curves(a, b, what):
    if len(a) != len(b):
        print(f"FAIL {what}: {len(a)} vs {len(b)} points")
        return False
    for ra, rb in zip(a, b):
        for key in ("J", "eta", "phi", "chi_f"):
            x, y = ra.get(key), rb.get(key)
            if x is None or y is None:
                continue
            if not (math.isnan(x) and math.isnan(y)) and abs(x - y) > 1e-9 * max(abs(x), abs(y), 1e-300):
                print(f"FAIL {what}: {key} {x} vs {y} at J = {ra['J']}")
                return False
    print(f"same curves: {what}")
    return True


if __name__ == "__main__":
    sys.exit(main())
