"""`dst show RUN.h5 --blocking` on a tiny run: each estimate's blocking curve gives
the error and the converged flag of the run's own summary (`dst show --json`), its
levels halve the blocks and double the block size, the plateau's verdict names the
samples the rule needs (16 blocks after the plateau level), and a missing file exits
non-zero naming it.
    show_blocking_test.py DST
"""
import json
import os
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
from tiny_run import run_tiny  # noqa: E402

DST = sys.argv[1]
MIN_BLOCKS = 16
failures = []


def check(ok, what):
    if not ok:
        failures.append(what)


def main():
    with tempfile.TemporaryDirectory() as work:
        run_h5 = run_tiny(DST, work, strain=2, sample_every=0.005, snapshot_every=0)
        summary = json.loads(subprocess.run([DST, "show", run_h5, "--json"], check=True, capture_output=True,
                                            text=True).stdout)
        shown = subprocess.run([DST, "show", run_h5, "--blocking", "--json"], capture_output=True, text=True)
        check(shown.returncode == 0, f"dst show --blocking --json exited {shown.returncode}: {shown.stderr}")
        blocking = json.loads(shown.stdout)
        check(blocking["samples"] == summary["samples"], f"samples {blocking['samples']} vs {summary['samples']}")
        for name in ("phi", "eta", "mu", "chi_f", "z", "pressure"):
            e = blocking["estimates"][name]
            # the same numbers as the summary's, bit for bit: the same samples, the same rule
            check(e["err"] == summary[name + "_err"], f"{name}: err {e['err']!r} vs the summary's "
                                                      f"{summary[name + '_err']!r}")
            check(e["converged"] == summary[name + "_err_converged"], f"{name}: converged differs")
            levels = e["levels"]
            check(levels and levels[0]["block_size"] == 1 and levels[0]["blocks"] == blocking["samples"],
                  f"{name}: level 0 is not the samples themselves")
            for a, b in zip(levels, levels[1:]):
                check(b["block_size"] == 2 * a["block_size"] and b["blocks"] == a["blocks"] // 2,
                      f"{name}: levels do not pair blocks ({a} -> {b})")
            needed = MIN_BLOCKS << (e["plateau"] + 1)
            check(e["samples_needed"] == needed, f"{name}: samples_needed {e['samples_needed']}, not {needed}")
            if e["converged"]:
                check(blocking["samples"] >= needed and e["verdict"].startswith("converged"),
                      f"{name}: converged with {blocking['samples']} samples, the rule needs {needed}")
            else:
                check(f"{needed} samples" in e["verdict"], f"{name}: verdict '{e['verdict']}' lacks {needed} samples")

        text = subprocess.run([DST, "show", run_h5, "--blocking"], capture_output=True, text=True)
        check(text.returncode == 0 and "phi: error" in text.stdout and "level  block" in text.stdout,
              f"text form: exit {text.returncode}, {text.stdout[:200]!r}")

        missing = os.path.join(work, "no_such_run.h5")
        r = subprocess.run([DST, "show", missing, "--blocking"], capture_output=True, text=True)
        check(r.returncode != 0 and missing in r.stderr, f"missing file: exit {r.returncode}, {r.stderr!r}")
    for f in failures:
        print("FAIL " + f)
    print("dst show --blocking matches the summary" if not failures else "")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
