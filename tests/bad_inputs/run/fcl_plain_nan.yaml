friction:
  fcl: nan
