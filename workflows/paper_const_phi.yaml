# The paper's constant-phi series (volume control, CLM), here phi = 0.43, 0.54, 0.63:
# rate = gammadot eta0 d / f_cl, so f_cl/(gammadot eta0 d) = 1/rate spans both sides of
# the cusp near 300. The fourth series, phi = 0.76, is paper_const_phi_dense (k_n = 2000
# f_cl/d up to rate 0.01) and paper_const_phi_stiff (k_n = 20000 f_cl/d from rate 0.01):
# at phi = 0.76 and rate >= 0.03 the pressure (~20 f_cl/d) overloads k_n = 2000 f_cl/d.
family: paper_const_phi
protocol: const_phi
base:
  system: {n: 948, lx: 47}
  contact: {kn: 2000}
  run: {strain: 20, target_rel_error: 0.03, settle_strain: 0.5}
  friction: {model: clm}
values:
  phi: [0.43, 0.54, 0.63]
  rate: {from: 1.0e-4, to: 1.0e-1, points: 7, spacing: log}
  # Two seeds per state point, as the pressure families.
  system.seed: [1, 2]
