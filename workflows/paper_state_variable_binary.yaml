# Binary mixtures as in paper_binary (same base), seed 2, to measure chi_f_force
# (the share of the contact normal force on frictional contacts) beside chi_f.
# Which fraction makes a CLM suspension comparable to a binary one: paper.yaml,
# figure s8_state_variable and the report's section on it.
family: paper_state_variable_binary
protocol: binary
base:
  system: {n: 948, lx: 47, seed: 2}
  contact: {kn: 2000}
  run: {strain: 5000, max_time: 20000, target_rel_error: 0.03, settle_strain: 0.5}
  output: {snapshot_every: 0}
values:
  J: [0.0316227766017, 0.01, 0.00316227766017, 0.001, 0.000316227766017]
  frictional_fraction: [0.2, 0.4, 0.6, 0.8]
