# Two targets writing one file would overwrite each other's product.
workflow: w
targets:
  left: {figure: plot.py, output: figures/phase_diagram.png}
  right: {figure: other.py, output: figures/phase_diagram.png}
