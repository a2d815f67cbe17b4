family: a/b
protocol: grid
values:
  system.seed: 1
