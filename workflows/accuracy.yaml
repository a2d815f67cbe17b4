# Accuracy against cost (issue 5): every point is one run of the reference scene's
# physics (CLM f_cl/(P d) = 0.1, pressure control, k_n/P = 2000, N = 948) at J = 1e-2,
# changed in one setting; its error is measured against a converged reference run
# (dt_factor 0.05, 40 strain). `dst make workflows/accuracy.yaml -j 2` computes what is
# missing (about 22 CPU minutes); the figure and summary land in results/accuracy/.
# The other regimes: accuracy_low_J.yaml (J = 1e-3), accuracy_near_jamming.yaml (1e-4).
workflow: accuracy
results: results   # the committed folder (run from the repository's root)
targets:
  accuracy_reference: {family: accuracy_reference.yaml}
  accuracy_dt: {family: accuracy_dt.yaml}
  accuracy_strain: {family: accuracy_strain.yaml}
  accuracy_kn: {family: accuracy_kn.yaml}
  accuracy_n256: {family: accuracy_n256.yaml}
  accuracy_n4096: {family: accuracy_n4096.yaml}
  accuracy_integrator: {family: accuracy_integrator.yaml}
  accuracy_figures:
    figure: ../scripts/figures/accuracy.py
    inputs: [accuracy_reference, accuracy_dt, accuracy_strain, accuracy_kn, accuracy_n256,
             accuracy_n4096, accuracy_integrator]
    output: accuracy
