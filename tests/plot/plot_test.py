"""`dst plot` on a tiny run: a non-empty PNG whose text fits its canvas
(DST_FIGURE_STRICT=1 makes dstfig.check_text_fits an error), by default next to
the run file; a missing path and a file that is no run file exit non-zero naming
the path.
    plot_test.py DST
"""
import os
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
from tiny_run import run_tiny  # noqa: E402

DST = sys.argv[1]
PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
failures = []


def check(ok, what):
    if not ok:
        failures.append(what)


def is_png(path):
    if not os.path.exists(path) or os.path.getsize(path) < 1000:
        return False
    with open(path, "rb") as f:
        return f.read(8) == PNG_SIGNATURE


def plot(*args):
    env = dict(os.environ, DST_FIGURE_STRICT="1")
    return subprocess.run([DST, "plot", *args], capture_output=True, text=True, env=env)


def main():
    with tempfile.TemporaryDirectory() as work:
        run_h5 = run_tiny(DST, work, strain=0.3, sample_every=0.01, snapshot_every=0.1)
        out = os.path.dirname(run_h5)

        png = os.path.join(work, "look.png")
        r = plot(run_h5, "-o", png)
        check(r.returncode == 0, f"dst plot -o exited {r.returncode}: {r.stderr}")
        check(is_png(png), f"{png}: not a non-empty PNG")

        r = plot(run_h5)
        check(r.returncode == 0, f"dst plot (default output) exited {r.returncode}: {r.stderr}")
        check(is_png(os.path.join(out, "run.png")), "no PNG next to the run file (out/run.png)")

        missing = os.path.join(work, "no_such_run.h5")
        r = plot(missing)
        check(r.returncode != 0, "a missing file exited 0")
        check(missing in r.stderr, f"a missing file: the message does not name it: {r.stderr!r}")

        not_a_run = os.path.join(work, "notes.h5")
        with open(not_a_run, "w") as f:
            f.write("not HDF5\n")
        r = plot(not_a_run)
        check(r.returncode != 0, "a file that is no run file exited 0")
        check(not_a_run in r.stderr, f"a file that is no run file: the message does not name it: {r.stderr!r}")
        check(not os.path.exists(os.path.join(work, "notes.png")), "a PNG was written for a file that is no run file")
    for line in failures:
        print("FAIL:", line)
    if failures:
        sys.exit(1)
    print("dst plot: PNG written (-o and default), bad paths refused by name")


if __name__ == "__main__":
    main()
