control:
  mode: volume
  phi: 0.96
