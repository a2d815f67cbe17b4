# The seed-2 half of paper_clm_pd (the same warm-start chains, the same ids), tabled
# on its own because these runs measure chi_f_force beside chi_f
# (paper_state_variable_binary.yaml says why).
family: paper_state_variable_clm
protocol: const_fcl_pd
warm_start: along J descending
base:
  system: {n: 948, lx: 47, seed: 2}
  contact: {kn: 2000}
  run: {strain: 5000, max_time: 20000, target_rel_error: 0.03, settle_strain: 0.5}
  output: {snapshot_every: 0}
values:
  fcl: [0.01, 0.03, 0.1, 0.3, 1, 3]
  J: {from: 1.0e-4, to: 1.0e-1, points: 7, spacing: log}
# The runs at J = 1e-4 are those of paper_clm_pd (the same overrides, the same ids).
overrides:
  - when: {J: {min: 5.0e-5, max: 1.0e-4}}
    set: {run.integrator: rkc}
