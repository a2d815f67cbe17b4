# The rkc accuracy chart at the lowest J the budget allows, J = 1e-5 (the paper's
# regime): rkc s = 16, 24 and 32 against explicit Euler, frictionless, mu = 1 and CLM
# f_cl/(P d) = 0.1 and 1, two seeds, one strain each (400 disks, Lx = 16).
#   dst make workflows/accuracy_rkc_low.yaml -j 2      (about an hour of CPU, most of it Euler)
workflow: accuracy_rkc_low
results: results   # the committed folder (run from the repository's root)
targets:
  accuracy_rkc_low_ref_euler: {family: accuracy_rkc_low_ref_euler.yaml}
  accuracy_rkc_low_ref_s16: {family: accuracy_rkc_low_ref_s16.yaml}
  accuracy_rkc_low_ref_s24: {family: accuracy_rkc_low_ref_s24.yaml}
  accuracy_rkc_low_ref_s32: {family: accuracy_rkc_low_ref_s32.yaml}
  accuracy_rkc_low_clm_euler: {family: accuracy_rkc_low_clm_euler.yaml}
  accuracy_rkc_low_clm_s16: {family: accuracy_rkc_low_clm_s16.yaml}
  accuracy_rkc_low_clm_s24: {family: accuracy_rkc_low_clm_s24.yaml}
  accuracy_rkc_low_clm_s32: {family: accuracy_rkc_low_clm_s32.yaml}
  accuracy_rkc_low_figures:
    figure: ../scripts/figures/accuracy_rkc.py
    inputs: [accuracy_rkc_low_ref_euler, accuracy_rkc_low_ref_s16, accuracy_rkc_low_ref_s24, accuracy_rkc_low_ref_s32,
             accuracy_rkc_low_clm_euler, accuracy_rkc_low_clm_s16, accuracy_rkc_low_clm_s24, accuracy_rkc_low_clm_s32]
    output: accuracy_rkc_low
