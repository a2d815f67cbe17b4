friction:
  frictional_fraction: -0.01
