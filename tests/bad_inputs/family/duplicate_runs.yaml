family: x
protocol: binary
values:
  frictional_fraction: [0.5, 0.5]
  J: 0.1
