control:
  J: .inf
