frction:
  fcl: 1
