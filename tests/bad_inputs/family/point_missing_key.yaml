family: x
protocol: binary
values:
  frictional_fraction: [0.5, 0.7]
  J: 0.01
  system.seed: [1, 2]
points:
  - {J: 0.01, frictional_fraction: 0.7}
