system:
  lx: .nan
