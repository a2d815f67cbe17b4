workflow: w
results: ""
targets:
  f: {family: families/small.yaml}
