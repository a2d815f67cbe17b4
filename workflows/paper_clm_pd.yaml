# CLM at constant f_cl/(P d). The fully frictional limit (f_cl = 0) is in paper_references.
family: paper_clm_pd
protocol: const_fcl_pd
warm_start: along J descending
base:
  system: {n: 948, lx: 47}
  contact: {kn: 2000}
  # max_time, not strain, bounds a run: phi needs thousands of eta0/P (docs/physics.md)
  run: {strain: 5000, max_time: 20000, target_rel_error: 0.03, settle_strain: 0.5}
  output: {snapshot_every: 0}   # the last snapshot only: J = 0.1 shears 2000 strain
values:
  fcl: [0.01, 0.03, 0.1, 0.3, 1, 3]
  J: {from: 1.0e-5, to: 1.0e-1, points: 9, spacing: log}
  # Two seeds per state point, as paper_binary; seed 2 is paper_state_variable_clm
  # (the same runs).
  system.seed: [1, 2]
# At J = 1e-4 the rkc integrator, which there agrees with explicit Euler within the
# accuracy chart's resolution for 7.7x fewer force evaluations (results/accuracy_rkc/,
# summarised in results/README.md). Not below: at J = 1e-5 the chart finds the CLM
# f_cl/(P d) = 1 eta 10 % and mu 8 % below Euler's (results/accuracy_rkc_low/; the
# CLM switch is where rkc's stresses move first), so the paper's regime stays on
# Euler. There 20000 eta0/P is 0.2 strain at J = 1e-5: allow 2e5 (2 strain), average
# at least 5e4, and settle by time, not by half a strain of Euler.
overrides:
  - when: {J: {min: 5.0e-5, max: 1.0e-4}}
    set: {run.integrator: rkc}
  # s = 16, not the s = 24 the chart also holds at 1e-4 (paper_binary): the runs below
  # warm-start from these, so another s would change their ids and redo them.
  - when: {J: {max: 4.0e-5}}
    set: {run.max_time: 200000, run.min_measure_time: 50000, run.settle_strain: 0.02}
