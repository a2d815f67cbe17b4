# Binary mixtures (paper Fig. 1): a fraction N_f of frictional disks, pressure
# control. J is the outer axis and descends, so the cheap high-J runs of every N_f
# finish first (run ids do not depend on the order).
family: paper_binary
protocol: binary
base:
  system: {n: 948, lx: 47}
  contact: {kn: 2000}
  # max_time, not strain, bounds a run: phi needs thousands of eta0/P (docs/physics.md)
  run: {strain: 5000, max_time: 20000, target_rel_error: 0.03, settle_strain: 0.5}
  output: {snapshot_every: 0}   # the last snapshot only: J = 0.1 shears 2000 strain
values:
  J: [0.1, 0.0316227766017, 0.01, 0.00316227766017, 0.001, 0.000316227766017, 0.0001,
      3.16227766017e-05, 1.0e-05]
  # 0.7 and 0.9 (chi_f ~ 0.5, 0.8) sample the binary law where most CLM runs lie
  # (chi_f > 0.7, figure s8) and where chi^b changes fastest.
  frictional_fraction: [0, 0.2, 0.4, 0.6, 0.7, 0.8, 0.9, 1]
  # Two seeds per state point (another packing, another choice of frictional disks):
  # a row is their mean, its error includes their spread (docs/workflows.md, "Tables").
  # One run's error misses that sample-to-sample variation (results/error_bars/).
  # Seed 2 is paper_state_variable_binary (the same runs).
  system.seed: [1, 2]
# Near jamming: the rkc integrator, which at J = 1e-3 and 1e-4 agrees with explicit
# Euler within the accuracy chart's resolution for 7.7x fewer force evaluations
# (results/accuracy_rkc/, summarised in results/README.md). The paper's regime
# (J <= 3e-5): 20000 eta0/P is 0.2 strain at J = 1e-5, so allow 2e5 (2 strain) and
# average at least 5e4, and settle by time, not by half a strain of Euler.
# At J = 1e-4 (and down to 5e-5) rkc takes s = 24 stages, which the chart holds there
# as it holds s = 16 (results/accuracy_rkc/: no observable outside at 1e-3 and 1e-4) for
# 1.5x fewer force evaluations per strain; at J = 1e-5 s = 24 moves phi under mu = 1
# (results/accuracy_rkc_low/), so below 5e-5 it stays s = 16.
overrides:
  - when: {J: {max: 1.0e-4}}
    set: {run.integrator: rkc}
  - when: {J: {min: 5.0e-5, max: 1.0e-4}}
    set: {run.rkc_stages: 24}
  - when: {J: {max: 4.0e-5}}
    set: {run.max_time: 200000, run.min_measure_time: 50000, run.settle_strain: 0.02}
  # J = 1e-5: up to 20 strain, not 6. After 6 strain phi's blocking estimate had
  # converged in 1 of the 16 runs (results/README.md, "The lowest J"). Runs stop on
  # their error target (run.target_*, converged errors) before the cap, so a cap
  # costs only the runs that need it. dst make goes on from the shorter runs
  # (docs/workflows.md, "Longer runs"): 2e6 eta0/P is a whole number of checkpoints,
  # so a later rise can go on from these too.
  - when: {J: {max: 2.0e-5}}
    set: {run.max_time: 2000000}
