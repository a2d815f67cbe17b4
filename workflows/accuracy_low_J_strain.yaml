# Low-J regime: measured strain, at the default dt_factor.
family: accuracy_low_J_strain
protocol: grid
base:
  system: {n: 948, lx: 47, seed: 4343}
  friction: {model: clm, fcl: 0.1}
  control: {mode: pressure, J: 1.0e-3}
  run: {strain: 20, target_rel_error: 0, settle_strain: 0.5}
values:
  run.strain: [5, 10]
