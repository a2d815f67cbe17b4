# The converged reference: a tenth of the stability-limited step, twice the strain.
family: accuracy_reference
protocol: grid
base:
  system: {n: 948, lx: 47, seed: 4242}
  friction: {model: clm, fcl: 0.1}
  control: {mode: pressure, J: 1.0e-2}
  run: {strain: 20, target_rel_error: 0, settle_strain: 0.5}
values:
  run.dt_factor: [0.05]
  run.strain: [40]
