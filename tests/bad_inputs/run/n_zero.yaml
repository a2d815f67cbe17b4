system:
  n: 0
