# The paper's phi = 0.76 constant-phi series at k_n = 2000 f_cl/d, up to rate 0.01. At
# rate 0.03 and 0.1 the pressure reaches ~20 f_cl/d (k_n/P ~ 100) and the runs blow up
# (overlap > 0.1 d); paper_const_phi_stiff takes those rates with k_n = 20000 f_cl/d.
family: paper_const_phi_dense
protocol: const_phi
base:
  system: {n: 948, lx: 47}
  contact: {kn: 2000}
  run: {strain: 20, target_rel_error: 0.03, settle_strain: 0.5}
  friction: {model: clm}
values:
  phi: [0.76]
  rate: {from: 1.0e-4, to: 1.0e-2, points: 5, spacing: log}
  # Two seeds per state point, as paper_const_phi.
  system.seed: [1, 2]
