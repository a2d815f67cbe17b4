control:
  J: 0
