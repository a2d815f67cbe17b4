friction:
  model: coulomb
