"""The tiny pressure-controlled run the command tests (`dst plot`, `dst show
--blocking`, `dst show CHECKPOINT.h5`) look at: 40 disks, a binary mix, no settling,
run by the real engine."""
import os
import signal
import subprocess
import time

TINY_RUN = """\
system: {{n: 40, lx: 8, seed: 7, excluded_layers: 1}}
friction: {{model: binary, frictional_fraction: 0.5}}
control: {{mode: pressure, J: 1.0e-2}}
run: {{strain: {strain}, settle_time: 0, undrained_settle_time: 0, sample_every: {sample_every}{extra}}}
output: {{snapshot_every: {snapshot_every}}}
"""


def write_tiny(work, strain, sample_every, snapshot_every, extra=""):
    """Writes the tiny scene's run file work/run.yaml (extra: more run keys, ", k: v")."""
    config = os.path.join(work, "run.yaml")
    with open(config, "w") as f:
        f.write(TINY_RUN.format(strain=strain, sample_every=sample_every, snapshot_every=snapshot_every,
                                extra=extra))
    return config


def run_tiny(dst, work, strain, sample_every, snapshot_every):
    """Runs the tiny scene in work/out with `dst run -q`; returns the path of its run.h5."""
    config = write_tiny(work, strain, sample_every, snapshot_every)
    out = os.path.join(work, "out")
    subprocess.run([dst, "run", config, "-o", out, "-q"], check=True, stdout=subprocess.DEVNULL)
    return os.path.join(out, "run.h5")


def interrupt_tiny(dst, work, strain, sample_every, checkpoint_every, min_checkpoints=2, timeout=120):
    """Starts the tiny scene (checkpointing every checkpoint_every strain) and stops it
    with SIGTERM once min_checkpoints checkpoints are written (their strains in the log
    are not needed: checkpoint.h5 is replaced each time, so its mtime is counted);
    returns the path of the checkpoint.h5 it leaves."""
    config = write_tiny(work, strain, sample_every, 0, extra=f", checkpoint_every: {checkpoint_every}")
    out = os.path.join(work, "out")
    checkpoint = os.path.join(out, "checkpoint.h5")
    run = subprocess.Popen([dst, "run", config, "-o", out, "-q"], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    seen, last = 0, None
    deadline = time.monotonic() + timeout
    while seen < min_checkpoints and run.poll() is None and time.monotonic() < deadline:
        if os.path.exists(checkpoint):
            stamp = os.stat(checkpoint).st_mtime_ns
            if stamp != last:
                seen, last = seen + 1, stamp
        time.sleep(0.02)
    if run.poll() is not None:
        raise RuntimeError(f"the tiny run ended (exit {run.returncode}) before {min_checkpoints} checkpoints")
    run.send_signal(signal.SIGTERM)
    _, err = run.communicate(timeout=timeout)
    if run.returncode != 3 or not os.path.exists(checkpoint):
        raise RuntimeError(f"the stopped tiny run exited {run.returncode} (3 expected) with checkpoint "
                           f"{os.path.exists(checkpoint)}: {err.decode()[-300:]}")
    return checkpoint
