# Accuracy against cost nearest jamming (issue 5): the chart of accuracy_low_J.yaml
# repeated at J = 1e-4 (phi ~0.01 below phi_c of the CLM at f_cl/Pd = 0.1; 10x the
# steps per strain of J = 1e-3) for time step, stiffness and strain (seed 4444; the
# reference and the dt series also seed 4445, as replicas).
# `dst make workflows/accuracy_near_jamming.yaml -j 2` (about 1.4 CPU hours) computes
# what is missing; the figure and summary land in results/accuracy_near_jamming/.
workflow: accuracy_near_jamming
results: results   # the committed folder (run from the repository's root)
targets:
  accuracy_near_jamming_reference: {family: accuracy_near_jamming_reference.yaml}
  accuracy_near_jamming_dt: {family: accuracy_near_jamming_dt.yaml}
  accuracy_near_jamming_kn: {family: accuracy_near_jamming_kn.yaml}
  accuracy_near_jamming_strain: {family: accuracy_near_jamming_strain.yaml}
  accuracy_near_jamming_figures:
    figure: ../scripts/figures/accuracy.py
    inputs: [accuracy_near_jamming_reference, accuracy_near_jamming_dt, accuracy_near_jamming_kn,
             accuracy_near_jamming_strain]
    output: accuracy_near_jamming
    args: [--prefix, accuracy_near_jamming_]
