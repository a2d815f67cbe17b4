workflow: w
targets:
  f: {figure: x.py, family: y.yaml}
