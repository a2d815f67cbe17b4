system:
  n: 3
 lx: 4
