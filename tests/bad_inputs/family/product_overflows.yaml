family: x
protocol: grid
max_runs: 9223372036854775807
values:
  system.seed: {from: 1, to: 4000000, points: 4000000}
  run.strain: {from: 1, to: 4000000, points: 4000000}
  run.transient: {from: 0, to: 0.5, points: 4000000}
