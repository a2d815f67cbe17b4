"""`dst show CHECKPOINT.h5` on a run in progress (the tiny run, stopped with SIGTERM
after a few checkpoints): the summary it would report if it ended there (termination
interrupted, in_progress, a strain short of run.strain, samples averaged so far),
and `--blocking` blocks those samples: its errors are that summary's, bit for bit. A
finished run.h5 is not in progress.
    show_in_progress_test.py DST
"""
import json
import os
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
from tiny_run import interrupt_tiny, run_tiny  # noqa: E402

DST = sys.argv[1]
RUN_STRAIN = 400  # far more than the test waits for: the run is stopped long before
failures = []


def check(ok, what):
    if not ok:
        failures.append(what)


def show_json(path, *extra):
    r = subprocess.run([DST, "show", path, "--json", *extra], capture_output=True, text=True)
    check(r.returncode == 0, f"dst show {path} {' '.join(extra)} --json exited {r.returncode}: {r.stderr}")
    return json.loads(r.stdout) if r.returncode == 0 else {}


def main():
    with tempfile.TemporaryDirectory() as work:
        checkpoint = interrupt_tiny(DST, work, strain=RUN_STRAIN, sample_every=0.005, checkpoint_every=0.25,
                                    min_checkpoints=3)
        summary = show_json(checkpoint)
        check(summary.get("in_progress") is True, f"in_progress {summary.get('in_progress')!r}")
        check(summary.get("termination") == "interrupted", f"termination {summary.get('termination')!r}")
        check("in progress" in summary.get("message", ""), f"message {summary.get('message')!r}")
        check(0 < summary.get("strain", 0) < RUN_STRAIN, f"strain {summary.get('strain')!r}")
        check(summary.get("samples", 0) > 0, f"samples {summary.get('samples')!r}")
        check(summary.get("phi", 0) > 0 and summary.get("phi_err", 0) > 0,
              f"phi {summary.get('phi')!r} ± {summary.get('phi_err')!r}")

        blocking = show_json(checkpoint, "--blocking")
        check(blocking.get("in_progress") is True, "--blocking: not in progress")
        check(blocking.get("samples") == summary.get("samples"),
              f"--blocking samples {blocking.get('samples')} vs {summary.get('samples')}")
        for name in ("phi", "eta", "mu", "chi_f"):
            e = blocking.get("estimates", {}).get(name, {})
            check(e.get("err") == summary.get(name + "_err"),
                  f"{name}: --blocking err {e.get('err')!r} vs the summary's {summary.get(name + '_err')!r}")
            check(e.get("converged") == summary.get(name + "_err_converged"), f"{name}: converged differs")

        text = subprocess.run([DST, "show", checkpoint], capture_output=True, text=True)
        check(text.returncode == 0 and "a run in progress" in text.stdout and "termination: interrupted" in text.stdout,
              f"text form: exit {text.returncode}, {text.stdout[:300]!r} {text.stderr!r}")

    with tempfile.TemporaryDirectory() as work:
        run_h5 = run_tiny(DST, work, strain=1, sample_every=0.005, snapshot_every=0)
        finished = show_json(run_h5)
        check("in_progress" not in finished, "a finished run.h5 says in_progress")
        check(show_json(run_h5, "--blocking").get("in_progress") is False, "--blocking of run.h5: in progress")
    for f in failures:
        print("FAIL " + f)
    print("dst show CHECKPOINT.h5 gives the summary so far" if not failures else "")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
