family: ../../etc
protocol: grid
values:
  system.seed: 1
