control:
  mode: volume
  phi: 0
