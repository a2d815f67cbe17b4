friction:
  model: binary
  frictional_fraction: 1.2
