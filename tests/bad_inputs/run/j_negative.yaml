control:
  mode: pressure
  J: -1.0e-3
