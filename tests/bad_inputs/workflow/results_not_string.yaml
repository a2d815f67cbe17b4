workflow: w
results: [a, b]
targets:
  f: {family: families/small.yaml}
