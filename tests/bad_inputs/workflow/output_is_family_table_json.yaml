# A figure whose output is a family's table.json would overwrite what the table's columns are.
workflow: w
targets:
  curve: {family: families/small.yaml}
  plot: {figure: plot.py, output: small/table.json}
