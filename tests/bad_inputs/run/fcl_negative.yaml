friction:
  model: clm
  fcl: -0.1
