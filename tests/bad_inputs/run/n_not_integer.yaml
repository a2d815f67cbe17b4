system:
  n: abc
