control:
  J: 0.001
run:
  transient: 5
  max_time: 1000
