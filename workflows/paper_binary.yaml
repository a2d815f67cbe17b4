# Binary mixtures: N_f from frictionless (0) to fully frictional (1).
family: paper_binary
protocol: binary
base:
  system: {n: 948, lx: 47}
  contact: {kn: 2000}
  run: {strain: 20}
values:
  frictional_fraction: [0, 0.2, 0.4, 0.5, 0.6, 0.8, 1]
  J: {from: 1.0e-4, to: 1.0e-1, points: 7, spacing: log}
