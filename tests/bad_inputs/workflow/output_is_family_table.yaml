# A figure whose output is a family's table would overwrite the table.
workflow: w
targets:
  curve: {family: families/small.yaml}
  plot: {figure: plot.py, output: small/table.csv}
