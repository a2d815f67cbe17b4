"""Shared pieces of the dst figure scripts (matplotlib from Debian, no other deps).

Every figure is drawn from files the workflow produced: family tables
(RESULTS/<family>/table.csv), fits (RESULTS/fits/*.json) and predictions
(RESULTS/predictions/*.csv). Restyle freely: nothing here computes physics
beyond evaluating the fitted laws of the paper (Eqs. phic, eta-chi, chi_f, phi).
"""
import functools
import json
import math
import os
import subprocess
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import matplotlib.text  # noqa: E402
import numpy as np  # noqa: E402

# The Python reader of dst results (python/dst_results), from this checkout.
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "python"))
import dst_results  # noqa: E402

STYLE = {
    "figure.figsize": (3.4, 2.7),
    "font.size": 8,
    "axes.labelsize": 9,
    "legend.fontsize": 6.5,
    "lines.markersize": 3.5,
    "errorbar.capsize": 1.5,
    "savefig.dpi": 200,
    "figure.constrained_layout.use": True,
}
plt.rcParams.update(STYLE)


def load_yaml(text):
    """YAML as dst reads it. PyYAML follows YAML 1.1, where `1e-4` (no dot) is a
    string; yaml-cpp, which dst uses, reads it as the number. Numbers in that form
    are resolved as floats here too, so a run file means the same to both."""
    import re
    import yaml

    class Loader(yaml.SafeLoader):
        pass

    Loader.add_implicit_resolver(
        "tag:yaml.org,2002:float",
        re.compile(r"^[-+]?(?:[0-9][0-9_]*(?:\.[0-9_]*)?|\.[0-9_]+)(?:[eE][-+]?[0-9]+)$"),
        list("-+0123456789."))
    return yaml.load(text, Loader=Loader)


def read_csv(path):
    """Rows of a dst CSV (tables, predictions) as dicts, numbers as floats; '#' lines
    skipped ([] for a missing path). The reader is python/dst_results (read_rows)."""
    return dst_results.read_rows(path)


def read_table(path):
    """The runs of a family table that finished (completed or target error reached)."""
    return [r for r in read_csv(path) if r.get("termination") in ("completed", "target_error_reached")]


def groups(rows, key):
    """Rows grouped by the value of one column, in sorted order. Float values are
    keyed at 6 significant digits: derived controls (f_cl/(gammadot eta0 d) from f_cl
    and J) carry rounding, and 30 and 30.000000001 are one series."""
    out = {}
    for r in rows:
        v = r[key]
        if isinstance(v, float) and math.isfinite(v):
            v = float(f"{v:.6g}")
        out.setdefault(v, []).append(r)
    return dict(sorted(out.items()))


def read_json(path):
    if not path or not os.path.exists(path):
        return None
    with open(path) as f:
        return json.load(f)


def value(fit, key):
    entry = fit.get(key) if fit else None
    if isinstance(entry, dict):
        return entry.get("value")
    return entry


def combination(fit, name, chi):
    """y(chi) = y_f chi^b + y_nf (1 - chi^b) (paper Eq. phic and the same for k, m)."""
    b = value(fit, "b_" + name)
    yf = value(fit, name + "_f")
    ynf = value(fit, name + "_nf")
    if None in (b, yf, ynf):
        return None
    g = chi ** b
    return yf * g + ynf * (1.0 - g)


def law_from_entry(entry):
    """A callable y(chi) from a FIT.json law entry (`laws.m`, `phi_model.kprime_law`):
    the combination form, or piecewise-linear interpolation between knots (constant
    beyond the end knots), as fitter/include/dst/fitter/chi_law.hpp defines it."""
    if not isinstance(entry, dict):
        return None
    if entry.get("form") == "combination":
        yf, ynf, b = entry["frictional"], entry["frictionless"], entry["b"]
        return lambda chi: yf * chi ** b + ynf * (1.0 - chi ** b)
    if entry.get("form") == "interpolated":
        xs = [k["chi"] for k in entry["knots"]]
        ys = [k["value"] for k in entry["knots"]]
        return lambda chi: float(np.interp(chi, xs, ys))
    return None


def law(fit, name):
    """phic(chi), k(chi) or m(chi) as predictions use them: the fit's `laws` section
    (combination law, or interpolation where the combination law is undetermined),
    else the top-level combination keys. None when not available."""
    laws = (fit or {}).get("laws")
    if isinstance(laws, dict):
        return law_from_entry(laws.get(name))
    if combination(fit, name, 0.5) is None:
        return None
    return lambda chi: combination(fit, name, chi)


def drawn_laws(fit, samples=200, seed=1):
    """Draws of (phic, k, m) from the fit's `laws.covariance`, as `dst predict` draws
    them (together; a combination law's b in ln b): a list of (phic, k, m) functions
    of chi, or [] when the FIT.json has no covariance (made by an older dst)."""
    laws = (fit or {}).get("laws") or {}
    cov = laws.get("covariance")
    entries = [laws.get(n) for n in ("phic", "k", "m")]
    if not cov or not all(isinstance(e, dict) for e in entries):
        return []
    mean, scale = [], []
    for e in entries:
        if e["form"] == "combination":
            mean += [e["frictional"], e["frictionless"], math.log(e["b"])]
            scale += [1.0, 1.0, 1.0 / e["b"]]
        else:
            mean += [k["value"] for k in e["knots"]]
            scale += [1.0] * len(e["knots"])
    n = len(mean)
    c = np.array(cov, dtype=float).reshape(n, n) * np.outer(scale, scale)
    draws = np.random.default_rng(seed).multivariate_normal(mean, c, size=samples, method="eigh")
    out = []
    for d in draws:
        fns, at = [], 0
        for e in entries:
            e = dict(e)
            if e["form"] == "combination":
                e["frictional"], e["frictionless"], e["b"] = d[at], d[at + 1], math.exp(d[at + 2])
                at += 3
            else:
                e["knots"] = [dict(k, value=d[at + i]) for i, k in enumerate(e["knots"])]
                at += len(e["knots"])
            fns.append(law_from_entry(e))
        out.append(tuple(fns))
    return out


def ln_eta_draw_sigma(draws, phi, chi):
    """Half the 15.87-84.13 % width of ln eta of Eq. 4 over drawn laws (drawn_laws)
    at (phi, chi): the laws' one sigma there. A draw whose phic is at or below phi
    is jammed (ln eta = inf), so this is inf when over 15.87 % of them jam."""
    ln = sorted(math.log(k(chi)) - m(chi) * math.log(pc(chi) - phi) if pc(chi) > phi and k(chi) > 0 else math.inf
                for pc, k, m in draws)
    lo, hi = ln[int(0.15865 * (len(ln) - 1))], ln[int(math.ceil(0.84135 * (len(ln) - 1)))]
    return (hi - lo) / 2 if math.isfinite(hi) else math.inf


def run_ln_eta_sigma(fit, row):
    """One sigma of ln(eta / Eq. 4) from the run itself: its eta error, with its
    phi error propagated through Eq. 4 (d ln eta / d phi = m / (phic - phi))."""
    chi, phi = row["chi_f"], row["phi"]
    slope = law(fit, "m")(chi) / (law(fit, "phic")(chi) - phi)
    return math.hypot(row["eta_err"] / row["eta"], slope * row["phi_err"])


def curve_at(rows, J):
    """One predicted curve (rows of a `dst predict` CSV) at J, interpolated in ln J
    between its two neighbouring valid points: ln eta (linear in ln eta), phi and
    chi_f (linear), and their one-sigma band half-widths, the larger of the two
    neighbours' (ln_eta_err for ln eta: inf where drawn models jam; NaN without a
    band). None outside the curve."""
    pts = sorted((r["J"], r) for r in rows
                 if r.get("valid", 1) == 1 and r["eta"] > 0 and math.isfinite(r["eta"]))
    for (ja, a), (jb, b) in zip(pts, pts[1:]):
        if ja <= J <= jb:
            t = (math.log(J) - math.log(ja)) / (math.log(jb) - math.log(ja)) if jb > ja else 0.0

            def half(k):
                return max(a.get(k + "_hi", math.nan) - a.get(k + "_lo", math.nan),
                           b.get(k + "_hi", math.nan) - b.get(k + "_lo", math.nan)) / 2

            return {"ln_eta": (1 - t) * math.log(a["eta"]) + t * math.log(b["eta"]),
                    "ln_eta_sigma": max(a.get("ln_eta_err", math.nan), b.get("ln_eta_err", math.nan)),
                    "phi": (1 - t) * a["phi"] + t * b["phi"], "phi_sigma": half("phi"),
                    "chi_f": (1 - t) * a["chi_f"] + t * b["chi_f"], "chi_f_sigma": half("chi_f")}
    return None


def equivalent_binary_chi(binary_rows, J, chi_f_force):
    """The chi_f of a binary mixture at the same J whose frictional contacts carry the
    same share of the normal force (chi_f_force): chi_f interpolated linearly against
    chi_f_force over the binary rows at this J (relative tolerance 1e-6), with the
    exact ends (0, 0) (no frictional disk) and (1, 1) (all frictional). NaN when no
    binary row has this J or chi_f_force is unknown (a run made before the column).
    ValueError when chi_f_force does not rise with chi_f over the rows: then no
    equivalent is defined."""
    pts = [(r["chi_f_force"], r["chi_f"]) for r in binary_rows
           if abs(r["J"] - J) <= 1e-6 * abs(J) and math.isfinite(r.get("chi_f_force", math.nan))]
    if not pts or not math.isfinite(chi_f_force):
        return math.nan
    pts = sorted([(0.0, 0.0)] + [p for p in pts if 0.0 < p[1] < 1.0] + [(1.0, 1.0)], key=lambda p: p[1])
    forces = [p[0] for p in pts]
    if any(b <= a for a, b in zip(forces, forces[1:])):
        raise ValueError(f"chi_f_force does not rise with chi_f in the binary rows at J = {J:g}: {pts}")
    return float(np.interp(chi_f_force, forces, [p[1] for p in pts]))


def eq4_residual(fit, draws, row, chi):
    """ln(eta / Eq. 4) of a run evaluated at its phi and at the given chi, with its
    one sigma: the run's own (run_ln_eta_sigma at that chi) and the laws' spread
    over the drawn laws (ln_eta_draw_sigma; inf where the draws jam). Returns
    (residual, run_sigma, laws_sigma); the residual is -inf when phi >= phic(chi)."""
    pred = eta_model(fit, row["phi"], chi)
    if not pred > 0:
        return -math.inf, math.nan, math.nan
    at = dict(row, chi_f=chi)
    laws_sigma = ln_eta_draw_sigma(draws, row["phi"], chi) if draws else math.nan
    return math.log(row["eta"] / pred), run_ln_eta_sigma(fit, at), laws_sigma


def residual_sigma(residual):
    """The one sigma of an eq4_residual: run and laws' sigma combined, the run's
    alone where the laws' is unknown (no draws) or unbounded (draws jam)."""
    _, run_sigma, laws_sigma = residual
    return math.hypot(run_sigma, laws_sigma) if math.isfinite(laws_sigma) else run_sigma


def laws_complete(fit):
    """True when phic, k and m are all available for Eq. 4 (some may be interpolated)."""
    return bool(fit) and all(law(fit, n) is not None for n in ("phic", "k", "m"))


def law_forms(fit):
    """Short description of how Eq. 4 is evaluated, e.g. 'm interpolated between groups'."""
    laws = (fit or {}).get("laws") or {}
    interp = [n for n in ("phic", "k", "m") if (laws.get(n) or {}).get("form") == "interpolated"]
    names = {"phic": "φc", "k": "k", "m": "m"}
    return (", ".join(names[n] for n in interp) + " interpolated") if interp else "combination laws"


def eta_model(fit, phi, chi):
    """eta/eta0 = k(chi) (phic(chi) - phi)^-m(chi) (paper Eq. eta-chi); NaN at or past phic."""
    phic, k, m = law(fit, "phic"), law(fit, "k"), law(fit, "m")
    if None in (phic, k, m) or phi >= phic(chi):
        return float("nan")
    return k(chi) * (phic(chi) - phi) ** (-m(chi))


def phi_model_at_eta(fit, eta, chi):
    """The φ at which the binary law (Eq. eta-chi) gives η/η0 = eta at χ_f = chi:
    φc(χ) − (η/k(χ))^(−1/m(χ)); with d φ/d ln η = (1/m)(η/k)^(−1/m) for the error."""
    phic, k, m = law(fit, "phic"), law(fit, "k"), law(fit, "m")
    if None in (phic, k, m) or not eta > 0:
        return float("nan"), float("nan")
    gap = (eta / k(chi)) ** (-1.0 / m(chi))
    return phic(chi) - gap, gap / m(chi)


def clm_excess_at_equal_eta(fit, row):
    """Δφ = φ_run − φ_law(η_run, χ_f): how much looser the CLM run is than the binary
    law at the same η and χ_f (negative: the CLM reaches that η at lower φ), with its
    error (the run's φ error and its η error carried through the law)."""
    phi_law, slope = phi_model_at_eta(fit, row["eta"], row["chi_f"])
    delta = row["phi"] - phi_law
    err = math.hypot(row["phi_err"], slope * row["eta_err"] / row["eta"])
    return delta, err


def binary_mu_at(binary_rows, J, chi):
    """μ (and its error) of the binary series at J and χ_f = chi: linear in χ_f between
    the binary rows at that J (their measured χ_f), NaN outside their range."""
    at_J = sorted((r for r in binary_rows if abs(r["J"] - J) <= 1e-9 * J and math.isfinite(r["mu"])),
                  key=lambda r: r["chi_f"])
    for a, b in zip(at_J, at_J[1:]):
        if a["chi_f"] <= chi <= b["chi_f"] and b["chi_f"] > a["chi_f"]:
            t = (chi - a["chi_f"]) / (b["chi_f"] - a["chi_f"])
            return (1 - t) * a["mu"] + t * b["mu"], math.hypot((1 - t) * a["mu_err"], t * b["mu_err"])
    return float("nan"), float("nan")


def chi_model(clm_fit, fcl, J):
    """chi_f(f_cl/Pd, J) of the CLM fit (paper Eq. chi_f with the laws of docs/fitting.md)."""
    model = (clm_fit or {}).get("chi_f_model", {}).get("model")
    if not model:
        return None
    if fcl <= 0:
        return 1.0
    get = lambda k: model[k]["value"] if isinstance(model[k], dict) else model[k]  # noqa: E731
    lx = math.log(fcl)
    k1 = 1.0 / (1.0 + math.exp(get("p1") * (lx - get("ln_x1"))))
    k2 = get("a2") + get("c2") * lx
    k3 = math.exp(get("a3") + get("c3") * lx)
    return k1 + (1 - k1) * J ** k2 / (k3 + J ** k2)


@functools.lru_cache(maxsize=None)
def git_describe():
    """The code version that draws the figures: `git describe`, with -dirty only when
    files outside results/ differ. A figure target runs after its fits rewrote files
    under results/, so plain --dirty would mark every regeneration dirty. Asked once
    per process: every saved figure (PNG and PDF) stamps it."""
    here = os.path.dirname(os.path.abspath(__file__))
    try:
        run = lambda *a: subprocess.run(["git", *a], cwd=here, capture_output=True, text=True,  # noqa: E731
                                        check=True).stdout
        top = run("rev-parse", "--show-toplevel").strip()
        describe = run("describe", "--always").strip()
        code_changes = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no", "--", ".",
                                       ":(exclude)results"], cwd=top, capture_output=True, text=True,
                                      check=True).stdout.strip()
        return describe + ("-dirty" if code_changes else "")
    except Exception:  # noqa: BLE001 - not a checkout
        return "unknown"


def portable_path(path):
    """`path` relative to the working directory when it lies below it: `dst make` passes
    the script's absolute path, and the recorded command (manifest, PNG and PDF
    metadata) should run from any clone and not change the bytes with the checkout's
    location."""
    rel = os.path.relpath(os.path.abspath(path))
    return path if rel.startswith("..") else rel


def drawn_texts(fig):
    """The text artists `fig` draws: figure texts, and per axes its titles, axis labels,
    notes, legend entries and the tick labels of ticks inside the view (matplotlib keeps
    label objects for ticks outside it, which it does not draw)."""
    texts = list(fig.texts)
    for ax in fig.axes:
        texts += [ax.title, ax._left_title, ax._right_title, ax.xaxis.label, ax.yaxis.label] + list(ax.texts)
        legend = ax.get_legend()
        if legend is not None:
            texts += list(legend.get_texts()) + [legend.get_title()]
        for axis in (ax.xaxis, ax.yaxis):
            low, high = sorted(axis.get_view_interval())
            for tick in axis.get_major_ticks() + axis.get_minor_ticks():
                if low <= tick.get_loc() <= high:
                    texts += [tick.label1, tick.label2]
    return [t for t in texts if t.get_visible() and t.get_text().strip()]


def text_outside_canvas(fig, tolerance_px=1.0):
    """The drawn text of `fig` whose extent reaches past the canvas, as (text, how far
    in pixels): a title cut off at the edge is a figure no referee accepts."""
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    canvas = fig.bbox
    out = []
    for text in drawn_texts(fig):
        box = text.get_window_extent(renderer)
        past = max(canvas.x0 - box.x0, box.x1 - canvas.x1, canvas.y0 - box.y0, box.y1 - canvas.y1)
        if past > tolerance_px:
            out.append((text.get_text(), past))
    return out


def check_text_fits(fig, name):
    """Says on stderr which text of figure `name` runs past its canvas, and stops with
    an error when DST_FIGURE_STRICT=1 (the test figures.text_fits); returns the list."""
    outside = text_outside_canvas(fig)
    for text, past in outside:
        print(f"figure {name}: text {text!r} runs {past:.0f} px past the canvas", file=sys.stderr)
    if outside and os.environ.get("DST_FIGURE_STRICT") == "1":
        raise SystemExit(f"figure {name}: {len(outside)} text(s) do not fit inside the canvas")
    return outside


class FigureWriter:
    """Saves each figure as PNG and PDF and records the command that made it. Text that
    does not fit inside the canvas is listed in the manifest (`text_outside`) and on
    stderr; with DST_FIGURE_STRICT=1 (the test figures.paper_text_fits) it is an error."""

    def __init__(self, output_dir):
        self.output_dir = output_dir
        os.makedirs(output_dir, exist_ok=True)
        self.made = []
        self.skipped = []
        self.command = " ".join([os.path.basename(sys.executable), portable_path(sys.argv[0])] + sys.argv[1:])

    def save(self, fig, name, inputs):
        outside = check_text_fits(fig, name)
        meta_png = {"Software": "dst " + git_describe(), "Description": self.command}
        # no CreationDate: the same inputs and code give the same bytes
        meta_pdf = {"Creator": "dst " + git_describe(), "Subject": self.command, "CreationDate": None}
        for ext, meta in (("png", meta_png), ("pdf", meta_pdf)):
            path = os.path.join(self.output_dir, f"{name}.{ext}")
            fig.savefig(path + ".part", format=ext, metadata=meta)
            os.replace(path + ".part", path)
        plt.close(fig)
        entry = {"figure": name, "inputs": sorted(set(inputs))}
        if outside:
            entry["text_outside"] = [text for text, _ in outside]
        self.made.append(entry)

    def skip(self, name, why):
        self.skipped.append({"figure": name, "why": why})
        print(f"figure {name}: skipped ({why})", file=sys.stderr)

    def finish(self):
        manifest = {"command": self.command, "git_describe": git_describe(),
                    "figures": self.made, "skipped": self.skipped}
        path = os.path.join(self.output_dir, "manifest.json")
        with open(path + ".part", "w") as f:
            json.dump(manifest, f, indent=2)
        os.replace(path + ".part", path)
        print(f"wrote {len(self.made)} figures to {self.output_dir}"
              + (f" ({len(self.skipped)} skipped, see manifest.json)" if self.skipped else ""))
