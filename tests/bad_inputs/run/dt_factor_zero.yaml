run:
  dt_factor: 0
