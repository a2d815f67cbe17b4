contact:
  kn: -.inf
