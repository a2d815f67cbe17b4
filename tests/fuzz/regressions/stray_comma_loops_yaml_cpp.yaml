,rction:
  fcl: 1
