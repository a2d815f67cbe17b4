#!/usr/bin/env python3
"""Stands in for `dst run RUN.yaml -o DIR` in sweep tests: writes summary.json and
a dummy run.h5 and end_state.h5 in well under a second, following the engine's
output contract.

Environment knobs (all optional):
  FAKE_RUNNER_LOG       append "<dir name> <initial.from>" to this file for every invocation
  FAKE_RUNNER_FAIL_IF   if this text occurs in RUN.yaml: blow up (exit 1, termination blow_up)
  FAKE_RUNNER_CRASH_IF  if this text occurs in RUN.yaml: leave a checkpoint, no summary, die by SIGKILL
  FAKE_RUNNER_SLEEP     seconds to sleep before writing (to test concurrency)
"""
import base64
import json
import math
import os
import signal
import sys
import time


def parse_canonical_yaml(text):
    """The canonical run YAML is two levels of `key: value`; enough for a fake."""
    config, section = {}, None
    for line in text.splitlines():
        if not line.strip():
            continue
        if not line.startswith(" "):
            section = line.rstrip(":")
            config[section] = {}
        else:
            key, _, value = line.strip().partition(": ")
            config[section][key] = value.strip('"')
    return config


def write_atomically(path, text):
    tmp = path + ".part"
    with open(tmp, "wb" if isinstance(text, bytes) else "w") as f:
        f.write(text)
    os.rename(tmp, path)


# An empty HDF5 file (800 bytes, made by h5py): dst make checks a finished run's
# run.h5 (and a warm-start source's end_state.h5) for damage, so the dummy must be
# readable HDF5. It has no checksum, as a run file of an older build, which is accepted.
EMPTY_HDF5 = base64.b64decode(
    "iUhERg0KGgoAAAAAAAgIAAQAEAAAAAAAAAAAAAAAAAD//////////yADAAAAAAAA//////////8A"
    "AAAAAAAAAGAAAAAAAAAAAQAAAAAAAACIAAAAAAAAAKgCAAAAAAAAAQABAAEAAAAYAAAAAAAAABEA"
    "EAAAAAAAiAAAAAAAAACoAgAAAAAAAFRSRUUAAAAA/////////////////////wAAAAAAAAAAAAAA"
    "AAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAA"
    "AAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAA"
    "AAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAA"
    "AAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAA"
    "AAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAA"
    "AAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAA"
    "AAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAA"
    "AAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAA"
    "AAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAABIRUFQ"
    "AAAAAFgAAAAAAAAACAAAAAAAAADIAgAAAAAAAAAAAAAAAAAAAQAAAAAAAABQAAAAAAAAAAAAAAAA"
    "AAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAA"
    "AAA=")


def main(argv):
    # dst make adds --continue-from DIR when a shorter finished run of the same state
    # point exists (sweep/src/continuation.hpp); the fake run only says so.
    continue_from = ""
    if len(argv) == 7 and argv[5] == "--continue-from":
        continue_from, argv = argv[6], argv[:5]
    if len(argv) != 5 or argv[1] != "run" or argv[3] != "-o":
        print("usage: fake_dst_run.py run RUN.yaml -o DIR [--continue-from DIR]", file=sys.stderr)
        return 2
    run_yaml, out_dir = argv[2], argv[4]
    text = open(run_yaml).read()
    config = parse_canonical_yaml(text)
    os.makedirs(out_dir, exist_ok=True)
    initial = config.get("initial", {}).get("from", "")
    if os.environ.get("FAKE_RUNNER_LOG"):
        with open(os.environ["FAKE_RUNNER_LOG"], "a") as log:
            log.write(f"{os.path.basename(os.path.normpath(out_dir))} {initial}\n")
    print(f"fake run of {run_yaml}")
    time.sleep(float(os.environ.get("FAKE_RUNNER_SLEEP", "0")))
    crash = os.environ.get("FAKE_RUNNER_CRASH_IF")
    if crash and crash in text:
        open(os.path.join(out_dir, "checkpoint.h5"), "w").write("partial")
        print("fake runner: dying mid-run", flush=True)
        os.kill(os.getpid(), signal.SIGKILL)
    control = config["control"]
    J = float(control["J"]) if control["mode"] == "pressure" else 0.01
    fail = os.environ.get("FAKE_RUNNER_FAIL_IF")
    blow_up = bool(fail and fail in text)
    # Seed replicas differ a little (make_scenarios.sh replicas); seed 1 is the default.
    phi = 0.8 - 0.2 * math.sqrt(J) + 0.002 * (int(config.get("system", {}).get("seed", 1)) - 1)
    summary = {
        "schema": "dst.run_summary", "schema_version": 1,
        "phi": phi, "phi_err": 0.001, "eta": 0.3 / J, "eta_err": 0.01 / J,
        "mu": 0.3, "mu_err": 0.01, "chi_f": 0.1, "chi_f_err": 0.01, "z": 3.2, "z_err": 0.05,
        "pressure": 1.0, "pressure_err": 0.01, "J": J, "fcl_pd": float(config["friction"]["fcl"]),
        "rate": float(control["rate"]), "strain": float(config["run"]["strain"]), "steps": 1000,
        "wall_seconds": 0.01, "transient_strain": 1.0,
        "termination": "blow_up" if blow_up else "completed",
        "message": "fake blow-up" if blow_up else "", "git_describe": "fake-runner",
    }
    if continue_from:
        summary["continued_from"] = os.path.basename(os.path.normpath(continue_from))
        summary["continued_from_strain"] = 1.0
    if not blow_up:
        write_atomically(os.path.join(out_dir, "run.h5"), EMPTY_HDF5)
        # As the engine, the end state after run.h5 (dst make falls back on it).
        write_atomically(os.path.join(out_dir, "end_state.h5"), EMPTY_HDF5)
    write_atomically(os.path.join(out_dir, "summary.json"), json.dumps(summary, indent=1))
    return 1 if blow_up else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
