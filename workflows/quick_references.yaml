# Frictionless and fully frictional (mu = 1) references: a grid over run keys.
family: quick_references
protocol: grid
base:
  system: {n: 240, lx: 16}
  run: {strain: 4, checkpoint_every: 1, undrained_settle_time: 500}  # CI-sized: a quarter of the default undrained settle
  output: {snapshot_every: 0}
  friction: {mu: 1}
values:
  friction.model: [frictionless, constant]
  control.J: [1.0e-2, 1.0e-1]
