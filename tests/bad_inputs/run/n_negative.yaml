system:
  n: -5
