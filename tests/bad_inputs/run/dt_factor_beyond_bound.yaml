run:
  dt_factor: 1.2
