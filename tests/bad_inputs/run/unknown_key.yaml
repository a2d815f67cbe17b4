system:
  n: 300
friction:
    fcll: 0.3
