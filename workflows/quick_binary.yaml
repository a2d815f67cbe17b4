# Binary mixtures at a few frictional fractions N_f; the binary fit reads its table.
family: quick_binary
protocol: binary
base:
  system: {n: 240, lx: 16}
  run: {strain: 4, checkpoint_every: 1}
  output: {snapshot_every: 0}
values:
  frictional_fraction: [0, 0.5, 1]
  J: {from: 1.0e-2, to: 1.0e-1, points: 3, spacing: log}
