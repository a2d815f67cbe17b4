workflow: w
results: /tmp/dst-results
targets:
  f: {family: families/small.yaml}
