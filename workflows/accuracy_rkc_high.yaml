# The rkc accuracy chart at J = 1e-2, where a rkc step (s = 32) spans about two
# sampling intervals: rkc s = 16 and 32 against explicit Euler, frictionless, mu = 1
# and CLM f_cl/(P d) = 1, two seeds, 50 strain each (400 disks, Lx = 16).
#   dst make workflows/accuracy_rkc_high.yaml -j 2      (about 15 CPU minutes)
workflow: accuracy_rkc_high
results: results   # the committed folder (run from the repository's root)
targets:
  accuracy_rkc_high_euler: {family: accuracy_rkc_high_euler.yaml}
  accuracy_rkc_high_s16: {family: accuracy_rkc_high_s16.yaml}
  accuracy_rkc_high_s32: {family: accuracy_rkc_high_s32.yaml}
  accuracy_rkc_high_figures:
    figure: ../scripts/figures/accuracy_rkc.py
    inputs: [accuracy_rkc_high_euler, accuracy_rkc_high_s16, accuracy_rkc_high_s32]
    output: accuracy_rkc_high
