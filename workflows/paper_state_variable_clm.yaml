# CLM at constant f_cl/(P d) as in paper_clm_pd (same base), seed 2, measuring
# chi_f_force beside chi_f (paper_state_variable_binary.yaml says why).
family: paper_state_variable_clm
protocol: const_fcl_pd
warm_start: along J descending
base:
  system: {n: 948, lx: 47, seed: 2}
  contact: {kn: 2000}
  run: {strain: 5000, max_time: 20000, target_rel_error: 0.03, settle_strain: 0.5}
  output: {snapshot_every: 0}
values:
  fcl: [0.3, 1, 3]
  # J = 0.1 heads the warm-start chain as in paper_clm_pd: the runs are then the
  # seed-2 replicas of that family too (the same ids), computed once.
  J: [0.1, 0.0316227766017, 0.01, 0.00316227766017, 0.001, 0.000316227766017]
