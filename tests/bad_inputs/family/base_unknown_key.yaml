family: x
protocol: binary
base:
  sytem: {n: 3}
values:
  frictional_fraction: 0.5
  J: 0.1
