"""A quick look at one run file (what `dst plot RUN.h5 [-o PNG]` runs).

    plot_run.py RUN.h5 [-o PNG]

Four panels: sigma_xy, phi and chi_f of the central band against strain, the
window the summary averages shaded (from /summary transient_strain to the end,
with the steady-state mean as a line), and the time-averaged velocity profile
v_x/(gammadot h) against the height in the gap. Read through python/dst_results
(load_run); the PNG goes next to the run file (RUN.png) unless -o says otherwise.
Exit 2, naming the file, when it cannot be read as a run file.
"""
import argparse
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "figures"))
import dstfig  # noqa: E402  (matplotlib with the Agg backend, dst_results on the path)
import numpy as np  # noqa: E402

plt = dstfig.plt
dst_results = dstfig.dst_results

# (series column, summary key, axis label)
SERIES_PANELS = (("sigma_xy", "sigma_xy", r"$\sigma_{xy}$"), ("phi", "phi", r"$\phi$"),
                 ("chi_f", "chi_f", r"$\chi_f$"))


def measured_window(run, strain):
    """(first, last) strain of the averaged window, or None for a file without a
    summary (a checkpoint of an unfinished run)."""
    transient = run.summary.get("transient_strain")
    if transient is None or not np.isfinite(transient) or len(strain) == 0:
        return None
    return float(transient), float(strain[-1])


def plot_series(ax, run, column, key, label, window):
    strain = np.asarray(run.series["strain"])
    ax.plot(strain, np.asarray(run.series[column]), lw=0.8, color="C0")
    if window:
        ax.axvspan(*window, color="C1", alpha=0.15, lw=0, label="averaged")
        mean = run.summary.get(key)
        if mean is not None and np.isfinite(mean):
            err = run.summary.get(key + "_err", np.nan)
            ax.hlines(mean, *window, color="C1", lw=1.0,
                      label=f"mean {mean:.4g}" + (f" ± {err:.2g}" if np.isfinite(err) else ""))
        ax.legend(loc="best", frameon=False)
    unit = run.units.get(column) or ""
    ax.set_ylabel(label + (f" [{unit}]" if unit and unit != "1" else ""))
    ax.set_xlabel(r"strain $\dot\gamma t$")


def plot_profile(ax, run):
    prof = run.velocity_profile
    y, v = prof["relative_height"], prof["v_over_gammadot_h"]
    ax.plot(v, y, "o-", ms=2.5, lw=0.8, color="C0", label="measured")
    ax.plot([-0.5, 0.5], [0.0, 1.0], "--", lw=0.8, color="0.5", label="affine")
    ax.set_xlabel(r"$v_x/(\dot\gamma h)$")
    ax.set_ylabel(r"$(y - y_\mathrm{bottom})/h$")
    ax.legend(loc="upper left", frameon=False)
    window = {"measured": "measured window"}.get(prof.get("window"), "every sample, transient included")
    ax.set_title(f"velocity profile ({window})", fontsize=8)


def title_of(run, path):
    s = run.summary
    parts = [os.path.basename(os.path.dirname(os.path.abspath(path))) or path, run.control_mode + " control"]
    if "J" in s and np.isfinite(s["J"]):
        parts.append(f"J = {s['J']:.3g}")
    parts.append(str(s.get("termination", "no summary (unfinished)")))
    return ", ".join(parts)


def main(argv=None):
    parser = argparse.ArgumentParser(description="Quick look at one dst run file")
    parser.add_argument("run", help="run.h5 or checkpoint.h5")
    parser.add_argument("-o", "--output", help="PNG to write (default: RUN.png next to the run file)")
    args = parser.parse_args(argv)
    try:
        run = dst_results.load_run(args.run, pandas=False)
    except (OSError, ValueError, KeyError) as e:
        print(f"plot_run: cannot read {args.run} as a dst run file: {e}", file=sys.stderr)
        return 2
    output = args.output or os.path.splitext(args.run)[0] + ".png"
    window = measured_window(run, np.asarray(run.series["strain"]))
    fig, axes = plt.subplots(2, 2, figsize=(7.0, 5.0))
    for ax, (column, key, label) in zip(axes.flat, SERIES_PANELS):
        plot_series(ax, run, column, key, label, window)
    plot_profile(axes.flat[3], run)
    fig.suptitle(title_of(run, args.run), fontsize=8)
    dstfig.check_text_fits(fig, os.path.basename(output))
    fig.savefig(output + ".part", format="png", dpi=120)
    os.replace(output + ".part", output)
    plt.close(fig)
    print(f"wrote {output}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
