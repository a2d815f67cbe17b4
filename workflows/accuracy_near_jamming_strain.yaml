# Strain length near jamming: 0.5 and 1 strain (the default runs 2).
family: accuracy_near_jamming_strain
protocol: grid
base:
  system: {n: 948, lx: 47, seed: 4444}
  friction: {model: clm, fcl: 0.1}
  control: {mode: pressure, J: 1.0e-4}
  run: {strain: 2, target_rel_error: 0, settle_strain: 0.5}
values:
  run.strain: [0.5, 1]
