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
  control.J: {from: 1.0e-4, to: 1.0e-1, points: 7, spacing: log}
  # Two seeds per state point, as paper_clm_pd.
  system.seed: [1, 2]
