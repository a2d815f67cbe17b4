# How far the rkc integrator can be trusted (the integrator issue): every rkc variant
# against explicit Euler on the same scenes (400 disks, Lx = 16, undrained, physics
# version 4): frictionless, mu = 1 and CLM f_cl/(P d) = 1 at J = 1e-3 and 1e-4, two
# seeds. Verdicts per observable (phi, eta, mu, chi_f, z) in
# results/accuracy_rkc/summary.json with the CPU per strain of each integrator.
#   dst make workflows/accuracy_rkc.yaml -j 2      (about an hour of CPU)
workflow: accuracy_rkc
results: results   # the committed folder (run from the repository's root)
targets:
  accuracy_rkc_euler: {family: accuracy_rkc_euler.yaml}
  accuracy_rkc_s16: {family: accuracy_rkc_s16.yaml}
  accuracy_rkc_s8: {family: accuracy_rkc_s8.yaml}
  accuracy_rkc_s24: {family: accuracy_rkc_s24.yaml}
  accuracy_rkc_s32: {family: accuracy_rkc_s32.yaml}
  accuracy_rkc_weak: {family: accuracy_rkc_weak.yaml}
  accuracy_rkc_figures:
    figure: ../scripts/figures/accuracy_rkc.py
    inputs: [accuracy_rkc_euler, accuracy_rkc_s16, accuracy_rkc_s8, accuracy_rkc_s24, accuracy_rkc_s32, accuracy_rkc_weak]
    output: accuracy_rkc
