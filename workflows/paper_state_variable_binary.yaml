# The seed-2 half of paper_binary (the same runs, the same ids), tabled on its own:
# these runs measure chi_f_force (the share of the contact normal force on frictional
# contacts) beside chi_f, the seed-1 runs predate the column. Which fraction makes a
# CLM suspension comparable to a binary one: paper.yaml, figure s8_state_variable and
# the report's section on it.
family: paper_state_variable_binary
protocol: binary
base:
  system: {n: 948, lx: 47, seed: 2}
  contact: {kn: 2000}
  run: {strain: 5000, max_time: 20000, target_rel_error: 0.03, settle_strain: 0.5}
  output: {snapshot_every: 0}
values:
  J: [0.1, 0.0316227766017, 0.01, 0.00316227766017, 0.001, 0.000316227766017, 0.0001]
  # 0.7 and 0.9 (chi_f ~ 0.5, 0.8) sample the binary law where most CLM runs lie
  # (chi_f > 0.7, figure s8) and where chi^b changes fastest.
  frictional_fraction: [0, 0.2, 0.4, 0.6, 0.7, 0.8, 0.9, 1]
# The runs at J = 1e-4 are those of paper_binary (the same overrides, the same ids).
overrides:
  - when: {J: {min: 5.0e-5, max: 1.0e-4}}
    set: {run.integrator: rkc, run.rkc_stages: 24}
