family: x
protocol: binary
values:
  frictional_fraction: .nan
  J: 0.1
