# Strain length at the default step (20 strain is in accuracy_dt).
family: accuracy_strain
protocol: grid
base:
  system: {n: 948, lx: 47, seed: 4242}
  friction: {model: clm, fcl: 0.1}
  control: {mode: pressure, J: 1.0e-2}
  run: {strain: 20, target_rel_error: 0, settle_strain: 0.5}
values:
  run.strain: [2, 5, 10]
