system:
  n: 300.5
