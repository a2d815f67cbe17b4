system:
  n: {a: 1}
