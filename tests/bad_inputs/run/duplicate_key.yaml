control:
  J: 0.1
  J: 0.2
