workflow: w
targets:
  a: {figure: x.py, inptus: [b]}
