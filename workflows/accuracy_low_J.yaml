# Accuracy against cost in the low-J regime (issue 5): the J = 1e-2 chart of
# accuracy.yaml repeated at J = 1e-3 for time step, stiffness and strain (seed 4343).
# `dst make workflows/accuracy_low_J.yaml -j 2` (about 30 CPU minutes) computes what is
# missing; the figure and summary land in results/accuracy_low_J/.
workflow: accuracy_low_J
results: results   # the committed folder (run from the repository's root)
targets:
  accuracy_low_J_reference: {family: accuracy_low_J_reference.yaml}
  accuracy_low_J_dt: {family: accuracy_low_J_dt.yaml}
  accuracy_low_J_kn: {family: accuracy_low_J_kn.yaml}
  accuracy_low_J_strain: {family: accuracy_low_J_strain.yaml}
  accuracy_low_J_figures:
    figure: ../scripts/figures/accuracy.py
    inputs: [accuracy_low_J_reference, accuracy_low_J_dt, accuracy_low_J_kn, accuracy_low_J_strain]
    output: accuracy_low_J
    args: [--prefix, accuracy_low_J_]
