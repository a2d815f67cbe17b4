workflow: w
targets:
  a: {figure: x.py, inputs: [b]}
  b: {figure: y.py, inputs: [a]}
