# Frictionless and fully frictional (constant mu = 1) references.
family: paper_references
protocol: grid
base:
  system: {n: 948, lx: 47}
  contact: {kn: 2000}
  run: {strain: 20, target_rel_error: 0.03, settle_strain: 0.5}
  friction: {mu: 1}
values:
  friction.model: [frictionless, constant]
  control.J: {from: 1.0e-4, to: 1.0e-1, points: 7, spacing: log}
