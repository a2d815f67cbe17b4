# Frictionless and fully frictional (constant mu = 1) references.
family: paper_references
protocol: grid
base:
  system: {n: 948, lx: 47}
  contact: {kn: 2000}
  # max_time, not strain, bounds a run: phi needs thousands of eta0/P (docs/physics.md)
  run: {strain: 5000, max_time: 20000, target_rel_error: 0.03, settle_strain: 0.5}
  output: {snapshot_every: 0}   # the last snapshot only: J = 0.1 shears 2000 strain
  friction: {mu: 1}
values:
  friction.model: [frictionless, constant]
  control.J: {from: 1.0e-5, to: 1.0e-1, points: 9, spacing: log}
  # Two seeds per state point, as paper_clm_pd.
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
  - when: {control.J: {max: 1.0e-4}}
    set: {run.integrator: rkc}
  - when: {control.J: {min: 5.0e-5, max: 1.0e-4}}
    set: {run.rkc_stages: 24}
  - when: {control.J: {max: 4.0e-5}}
    set: {run.max_time: 200000, run.min_measure_time: 50000, run.settle_strain: 0.02}
  # J = 1e-5: 6 strain, not 2, as paper_binary (its comment says why); dst make goes on
  # from the 2-strain runs (docs/workflows.md, "Longer runs").
  - when: {control.J: {max: 2.0e-5}}
    set: {run.max_time: 600000}
