"""The report's sections on the shape of the flow curves: cusps and negative dynamic
compressibility along the CLM series (data and prediction), and DST at constant phi. Each
section writes its lines with w() and adds its one-line verdict to brief and its claim row to
claims."""
import glob
import json
import math
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "figures"))
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "python"))
import dstfig  # noqa: E402
from dst_results import paper  # noqa: E402


def compressibility_section(w, R, tables, brief, claims):
    w("## Cusps and negative dynamic compressibility\n")
    w("From the data. Along a constant f_cl/(γ̇η0 d) series γ̇ and f_cl are fixed and P "
      f"grows as J falls. The paper finds, for f_cl/(γ̇η0 d) ≳ {paper.NEGATIVE_COMPRESSIBILITY_FCL_GD:g}, φ *falling* while P rises "
      "(a negative dynamic compressibility, which draws a cusp in η(φ)). For constant "
      "f_cl/(P d) it finds η and φ both monotonic. A step counts as significant when "
      "|Δφ| > 2 σ (σ combining both runs' errors).\n")
    falling = {}  # protocol label -> (values with a significant fall, values without, agrees with the paper)
    series = {}  # (prediction file, curve value) -> (the data fall?, lowest J, highest J)
    for name, col, label in (("clm_gd", "fcl_gd", "f_cl/(γ̇η0 d)"), ("clm_pd", "fcl", "f_cl/(P d)")):
        rows = tables[name]
        if not rows:
            w(f"- paper_{name}: no data yet.")
            continue
        falling[label] = ([], [], [])
        for value, g in dstfig.groups(rows, col).items():
            g = sorted(g, key=lambda r: -r["J"])  # J falling: P rising at fixed gammadot
            falls = []
            for a, b in zip(g, g[1:]):
                dphi = b["phi"] - a["phi"]
                sig = math.hypot(a["phi_err"], b["phi_err"])
                if dphi < -2 * sig:
                    falls.append(f"J {a['J']:.2g}→{b['J']:.2g}: φ {a['phi']:.4f}→{b['phi']:.4f}")
            phis = [r["phi"] for r in g]
            series[(f"const_{'fcl_gd' if name == 'clm_gd' else 'fcl_pd'}", value)] = (bool(falls), g[-1]["J"], g[0]["J"])
            falling[label][0 if falls else 1].append(f"{value:g}")
            # the paper: falls (cusps) for f_cl/(gammadot eta0 d) >~ 300, none at constant f_cl/(P d)
            expected = name == "clm_gd" and value >= paper.NEGATIVE_COMPRESSIBILITY_FCL_GD * (1 - 1e-9)
            falling[label][2].append(bool(falls) == expected)
            state = (f"φ falls as J falls at {len(falls)} step(s) ({'; '.join(falls)})"
                     if falls else "φ never falls significantly as J falls")
            w(f"- paper_{name}, {label} = {value:g} ({len(g)} runs, φ {min(phis):.3f}–{max(phis):.3f}): {state}")
    w("")
    along = prediction_falls_along_curves(R, series)
    if along:
        same = [key for key, (data_falls, _, _) in series.items() if key in along and along[key] == data_falls]
        other = [key for key in series if key in along and key not in same]
        w("The prediction of the same statement: along each curve in the (J, f_cl/(P d)) plane φ falls as J "
          "falls wherever `phi_falls_as_P_rises` is 1 in `predictions/const_fcl_*.csv` (the curve's own "
          "derivative, for either protocol: the state depends only on J and f_cl/(P d)). Within each data "
          f"series' J range the prediction and the data agree on whether φ falls in {len(same)} of "
          f"{len(same) + len(other)} series"
          + (" (not at " + ", ".join(f"{k[0][6:]} = {k[1]:g}: data {'fall' if series[k][0] else 'none'}, "
                                     f"prediction {'falls' if along[k] else 'none'}" for k in other) + ")"
             if other else "")
          + ". The table's last column is another derivative: dφ/d log P at fixed γ̇ *and fixed f_cl*, "
          "which crosses from one f_cl/(P d) curve to the next. Along a constant-f_cl/(γ̇η0 d) curve γ̇ and "
          "f_cl are fixed, so there the two coincide; along a constant-f_cl/(P d) curve f_cl moves with P, "
          "and a negative fixed-f_cl compressibility at its state points (the table's entries for "
          "`const_fcl_pd.csv.json`) does not make φ fall along it: the paper's \"monotonic at constant f_cl/(P d)\" and "
          "those entries are statements about different derivatives, and both hold.\n")
    if falling:
        agree = [a for _, _, flags in falling.values() for a in flags]
        claims.append((f"φ falls as P rises (negative dynamic compressibility, cusps) for f_cl/(γ̇η0 d) ≳ "
                       f"{paper.NEGATIVE_COMPRESSIBILITY_FCL_GD:g}, never at constant f_cl/(P d)",
                       "; ".join(f"constant {label}: at {', '.join(yes) or 'none'}" for label, (yes, _, _) in falling.items()),
                       "agrees" if all(agree) else "differs"))
        brief.append("**Negative dynamic compressibility** (φ falling as P rises, the paper's cusp; data): "
                     + "; ".join(f"constant {label}: at {', '.join(yes) or 'none'}"
                                 + (f" (not at {', '.join(no)})" if no else "")
                                 for label, (yes, no, _) in falling.items())
                     + f". The paper: for f_cl/(γ̇η0 d) ≳ {paper.NEGATIVE_COMPRESSIBILITY_FCL_GD:g}, and not at constant f_cl/(P d); "
                     + (f"{sum(sum(a) for _, _, a in falling.values())} of "
                        f"{sum(len(a) for _, _, a in falling.values())} series agree with that")
                     + (f"; the prediction says the same along {sum(along.get(k) == v[0] for k, v in series.items())} "
                        f"of {sum(k in along for k in series)} series (the table's fixed-f_cl compressibility "
                        "at constant f_cl/(P d) is a different derivative, see below)." if along else "."))
    side = sorted(glob.glob(os.path.join(R, "predictions", "*.csv.json")))
    if side:
        w("The same statements from the predictions of the CLM fit (`dst predict`; the fixed-γ̇ "
          "dynamic compressibility dφ/d log P < 0, and cusps where φ(J) turns back):\n")
        w("| prediction | curve | cusps (J) | negative compressibility at fixed γ̇ and f_cl (J range) |\n|---|---|---|---|")
        for path in side:
            s = json.load(open(path))
            for c in s.get("curves", []):
                param = next((f"{k} = {c[k]}" for k in ("fcl_pd", "fcl_gd", "alpha") if k in c), "")
                if "D" in c:
                    param += f", D = {c['D']}"
                cusps = ", ".join(f"{k['J']:.2g}" for k in c.get("cusps", []) if k.get("kind") == "phi_turning") or "none"
                neg = ", ".join(f"{r['J'][0]:.2g}–{r['J'][1]:.2g}" for r in c.get("negative_compressibility", [])) or "none"
                w(f"| `{os.path.relpath(path, R)}` | {param} | {cusps} | {neg} |")
        w("")
    else:
        w("Not available yet: the predictions need the CLM fit (`fits/clm.json`).\n")


def prediction_falls_along_curves(R, series):
    """For each (prediction, curve value) of `series`: does the predicted φ fall as J falls
    somewhere inside that data series' J range (phi_falls_as_P_rises = 1 at a valid
    point of the curve)? Series without a predicted curve are left out."""
    out = {}
    for pred in {key[0] for key in series}:
        rows = dstfig.read_csv(os.path.join(R, "predictions", pred + ".csv")) or []
        if not rows or "phi_falls_as_P_rises" not in rows[0]:
            continue
        param = next(iter(rows[0]))  # the first column names the curve
        for (p, value), (_, j_low, j_high) in series.items():
            if p != pred:
                continue
            curve = [r for r in rows if abs(r[param] - value) <= 1e-9 * abs(value) and r.get("valid", 1) == 1]
            if curve:
                out[(p, value)] = any(r["phi_falls_as_P_rises"] == 1 for r in curve
                                      if j_low * (1 - 1e-9) <= r["J"] <= j_high * (1 + 1e-9))
    return out


def contact_kn_of(records, family):
    """k_n of a family's runs, from their configurations (one value per family)."""
    values = {r["config"]["contact"]["kn"] for r in records if "paper_" + family in r["families"]}
    assert len(values) <= 1, f"paper_{family} mixes k_n values {values}"
    return values.pop() if values else None


def constant_phi_section(w, records, tables, brief, claims):
    w("## DST at constant φ\n")
    if tables["const_phi"]:
        w("η/η0 against rate = γ̇η0 d/f_cl (volume control, CLM). Runs that failed (listed "
          "under Families) are missing from these series.\n")
        kn_reference, kn_stiff = contact_kn_of(records, "const_phi"), contact_kn_of(records, "const_phi_stiff")
        series = (("const_phi", "const_phi_dense"), kn_reference), (("const_phi_stiff",), kn_stiff)
        series = [(names, kn) for names, kn in series if kn is not None]
        dst_jumps, dst_jump_values = [], []
        for names, kn_value in series:
            kn = f"k_n = {kn_value:g} f_cl/d"
            rows = [r for n in names for r in tables[n]]
            for phi, g in sorted(dstfig.groups(rows, "phi_target").items()):
                g = sorted(g, key=lambda r: r["rate"])
                jumps = [g[i + 1]["eta"] / g[i]["eta"] for i in range(len(g) - 1)]
                # the stiffness relative to the stress it carries (the paper keeps k_n/P ~ 2000)
                soft = min(kn_value / r["pressure"] for r in g if r["pressure"] > 0)
                rates = f"rate {g[0]['rate']:.3g}–{g[-1]['rate']:.3g}, smallest k_n/P {soft:.0f}"
                if jumps and kn_value == kn_reference:
                    dst_jumps.append(f"×{max(jumps):.1f} at φ = {phi:g}")
                    dst_jump_values.append(max(jumps))
                w(f"- φ = {phi:g} ({kn}, {len(g)} runs, {rates}): η/η0 from {g[0]['eta']:.3g} to "
                  f"{g[-1]['eta']:.3g}; largest jump between neighbouring rates ×{max(jumps):.2f}"
                  if jumps else f"- φ = {phi:g} ({kn}): one rate, η/η0 = {g[0]['eta']:.3g}")
        if dst_jumps:
            grows = all(a < b for a, b in zip(dst_jump_values, dst_jump_values[1:]))
            claims.append(("At constant φ, η jumps with the rate (DST), more the denser the suspension",
                           f"largest jumps {', '.join(dst_jumps)} (k_n = {kn_reference:g} f_cl/d)",
                           "agrees" if grows else "differs"))
            brief.append(f"**DST at constant φ** (largest η jump between neighbouring rates, k_n = {kn_reference:g} f_cl/d): "
                         + ", ".join(dst_jumps) + ("; the jump grows with φ, as in the paper" if grows else
                                                   "; the jump does not grow steadily with φ (in the paper it does)")
                         + f". Where k_n/P falls far below the paper's {paper.KN_OVER_P:g}, part of the jump is softening "
                         "(each series' smallest k_n/P is under DST at constant φ).")
        # The same (phi, rate) at both stiffnesses: how far k_n/P moves eta.
        soft = {(round(r["phi_target"], 6), round(r["rate"], 9)): r for r in tables["const_phi"] + tables["const_phi_dense"]}
        for r in tables["const_phi_stiff"]:
            s_ = soft.get((round(r["phi_target"], 6), round(r["rate"], 9)))
            if s_:
                w(f"\nAt φ = {r['phi_target']:g}, rate {r['rate']:.3g} both stiffnesses ran: η/η0 = {s_['eta']:.3g} ± "
                  f"{s_['eta_err']:.2g} at k_n/P = {kn_reference / s_['pressure']:.0f} and {r['eta']:.3g} ± "
                  f"{r['eta_err']:.2g} at k_n/P = {kn_stiff / r['pressure']:.0f} (φ measured {s_['phi']:.4f} and "
                  f"{r['phi']:.4f}). Near jamming η depends on the stiffness relative to the stress, so "
                  "volume-controlled series at high rate need k_n scaled to the stress they reach (the paper keeps "
                  f"k_n/P ≈ {paper.KN_OVER_P:g}); the jump read off the k_n = {kn_reference:g} series at "
                  f"φ = {r['phi_target']:g} mixes DST with softening.")
        w("")
    else:
        w("Not run yet (lowest priority of this session's compute).\n")
