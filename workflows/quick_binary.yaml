# Binary mixtures at a few frictional fractions N_f; the binary fit reads its table
# (it needs at least 4 groups of at least 4 J values to determine its laws).
family: quick_binary
protocol: binary
base:
  system: {n: 240, lx: 16}
  run: {strain: 4, checkpoint_every: 1, undrained_settle_time: 500}  # CI-sized: a quarter of the default undrained settle
  output: {snapshot_every: 0}
values:
  frictional_fraction: [0, 0.25, 0.5, 0.75, 1]
  J: {from: 1.0e-2, to: 1.0e-1, points: 5, spacing: log}
