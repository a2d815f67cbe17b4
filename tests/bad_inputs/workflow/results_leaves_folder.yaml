workflow: w
results: ../outside
targets:
  f: {family: families/small.yaml}
