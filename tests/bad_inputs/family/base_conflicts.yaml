family: x
protocol: binary
base:
  friction: {model: clm}
values:
  frictional_fraction: 0.5
  J: 0.1
