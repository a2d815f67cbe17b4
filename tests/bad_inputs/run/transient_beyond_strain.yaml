run:
  strain: 5
  transient: 6
