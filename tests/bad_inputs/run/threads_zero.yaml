run:
  threads: 0
