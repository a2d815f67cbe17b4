# The densest constant-phi series at its highest rates, with stiffer disks. At phi = 0.76
# and rate >= 0.03 the pressure reaches ~20 f_cl/d, i.e. k_n/P ~ 100 with k_n = 2000 f_cl/d,
# and those runs of paper_const_phi blow up (overlap > 0.1 d). k_n = 20000 f_cl/d restores
# k_n/P ~ 1000, the paper's stiffness regime. rate = 0.01 is shared with paper_const_phi so
# that the table shows how far the stiffness moves eta there.
family: paper_const_phi_stiff
protocol: const_phi
base:
  system: {n: 948, lx: 47}
  contact: {kn: 20000}
  run: {strain: 20, target_rel_error: 0.03, settle_strain: 0.5}
  friction: {model: clm}
values:
  phi: [0.76]
  rate: [0.01, 0.0316227766017, 0.1]
  # Two seeds per state point, as paper_const_phi.
  system.seed: [1, 2]
