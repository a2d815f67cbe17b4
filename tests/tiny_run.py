"""The tiny pressure-controlled run the command tests (`dst plot`, `dst show
--blocking`) look at: 40 disks, a binary mix, no settling, run by the real engine."""
import os
import subprocess

TINY_RUN = """\
system: {{n: 40, lx: 8, seed: 7, excluded_layers: 1}}
friction: {{model: binary, frictional_fraction: 0.5}}
control: {{mode: pressure, J: 1.0e-2}}
run: {{strain: {strain}, settle_time: 0, undrained_settle_time: 0, sample_every: {sample_every}}}
output: {{snapshot_every: {snapshot_every}}}
"""


def run_tiny(dst, work, strain, sample_every, snapshot_every):
    """Runs the tiny scene in work/out with `dst run -q`; returns the path of its run.h5."""
    config = os.path.join(work, "run.yaml")
    with open(config, "w") as f:
        f.write(TINY_RUN.format(strain=strain, sample_every=sample_every, snapshot_every=snapshot_every))
    out = os.path.join(work, "out")
    subprocess.run([dst, "run", config, "-o", out, "-q"], check=True, stdout=subprocess.DEVNULL)
    return os.path.join(out, "run.h5")
