family: x
protocol: binary
values:
  frictional_fraction: [0.5, 0.7]
  J: 0.01
  system.seed: [1, 2]
points:
  - {J: 0.01, frictional_fraction: 0.7, system.seed: 3}
  - {J: 1.0e-2, frictional_fraction: 0.70, system.seed: 2}
