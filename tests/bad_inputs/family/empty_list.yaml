family: x
protocol: binary
values:
  frictional_fraction: []
  J: 0.1
