control:
  mode: volume
friction:
  fcl: 0.5
