workflow: w
targets:
  a: {family: nothere.yaml}
