"""The report's section on explicit Euler's accuracy against cost: the three charts of
workflows/accuracy.yaml (J = 1e-2), accuracy_low_J.yaml (1e-3) and
accuracy_near_jamming.yaml (1e-4), every number read from their summary.json
(scripts/figures/accuracy.py writes them), none typed. docs/performance.md keeps the
conclusions in words and points here for the numbers.
"""
import os

import dstfig

# chart folder -> what the regime is, in words (the numbers come from the summary)
EULER_CHARTS = (("accuracy", "high J"), ("accuracy_low_J", "low J"), ("accuracy_near_jamming", "near jamming"))


def _value(v):
    return f"{v:g}" if isinstance(v, (int, float)) else str(v)


def _signed(p, key, abs_key, scale=1.0, digits=4):
    """The signed difference when the summary has it (charts made since the signs were
    kept), else the absolute one marked as such."""
    if key in p:
        return f"{scale * p[key]:+.{digits}f}"
    return f"abs {scale * p[abs_key]:.{digits}f}"  # a '|' would end the table cell


def _chart_rows(w, summary):
    w("| setting | value | replicas | CPU s | Δη/η (%) | Δφ | verdict |\n|---|---|---|---|---|---|---|")
    for p in summary["points"]:
        w(f"| {p['setting']} | {_value(p['value'])} | {p.get('replicas', 1)} | {p['cpu_seconds']:.0f} | "
          f"{_signed(p, 'eta_rel_delta', 'eta_rel_error', 100, 1)} ± {100 * p['eta_rel_error_err']:.1f} | "
          f"{_signed(p, 'phi_delta', 'phi_abs_error')} ± {p['phi_abs_error_err']:.4f} | {p['verdict']} |")
    for f in summary.get("failed", []):
        w(f"| dt_factor | {_value(f.get('dt_factor'))} | 1 | – | – | – | failed: {f['reason'][:110]}… |")
    w("")


def _dt_conclusion(summary):
    """The dt series in one sentence: the dt_factors with no point outside, and which failed."""
    dts = [p for p in summary["points"] if p["setting"] == "dt_factor"]
    if not dts:
        return ""
    ok = sorted(p["value"] for p in dts if p["verdict"] != "outside")
    out = sorted(p["value"] for p in dts if p["verdict"] == "outside")
    failed = sorted(f["dt_factor"] for f in summary.get("failed", []) if f.get("dt_factor") is not None)
    text = (f"dt_factor {', '.join(_value(v) for v in ok)}: none outside the tolerances" if ok else "")
    if out:
        text += f"; outside: {', '.join(_value(v) for v in out)}"
    if failed:
        text += f"; failed (stopped before measuring): {', '.join(_value(v) for v in failed)}"
    return text


def euler_accuracy_section(w, R, brief):
    w("## Explicit Euler: accuracy against cost\n")
    charts = [(name, words, dstfig.read_json(os.path.join(R, name, "summary.json"))) for name, words in EULER_CHARTS]
    charts = [c for c in charts if c[2] and c[2].get("reference")]
    if not charts:
        w("No Euler accuracy chart yet (`dst make workflows/accuracy.yaml`).\n")
        return
    first = charts[0][2]["tolerances"]
    w("Each chart changes one setting of a CLM scene against a converged reference run "
      f"(`workflows/accuracy*.yaml`, N = 948). A point is within (|Δ| + 2σ inside {100 * first['eta_rel']:g} % in η "
      f"and {first['phi_abs']:g} in φ), outside (|Δ| − 2σ beyond one of them) or unresolved; σ combines both runs' "
      "standard errors, replica spread included where a row has seed replicas. CPU s is the run's own "
      "`cpu_seconds` (per run for replica rows). What the numbers mean for the defaults is in "
      "docs/performance.md (\"Accuracy against cost\").\n")
    dt_lines = []  # the dt conclusion per chart, for the "In short" line
    for name, words, s in charts:
        ref, regime = s["reference"], s["regime"]
        versions = s.get("physics_versions")
        w(f"### {words}: J = {regime['J']:g}, f_cl/(P d) = {regime['fcl']:g} (`results/{name}/`)\n")
        w(f"Reference: dt_factor {ref['dt_factor']:g}, {ref['strain']:g} strain, {ref['replicas']} seed{'s' if ref['replicas'] > 1 else ''}, "
          f"φ = {ref['phi']:.4f} ± {ref['phi_err']:.4f}, η/η0 = {ref['eta']:.4g} ± {ref['eta_err']:.2g}, "
          f"{ref['cpu_seconds']:.0f} CPU s"
          + (f"; physics version {', '.join(str(v) for v in versions)} of the records" if versions else "")
          + f"; chart made at {s['git_describe']}.\n")
        _chart_rows(w, s)
        dt = _dt_conclusion(s)
        if dt:
            w(f"In time step: {dt}.\n")
            dt_lines.append(f"J = {regime['J']:g}: {dt}")
    if dt_lines:
        brief.append("**Euler's time step:** " + "; ".join(dt_lines) + " (see Explicit Euler: accuracy against cost).")
