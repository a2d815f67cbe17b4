workflow: w
targets:
  f: {figure: x.py, output: ../../etc/x}
