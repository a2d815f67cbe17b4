# The converged reference near jamming: a quarter of the default step, 1.5x the strain,
# two seeds (replicas). One seed was not enough: near jamming phi over 2-3 strain
# differs between seeds and trajectories by ~0.003, and the dt series' two seeds
# showed opposite trends with dt.
family: accuracy_near_jamming_reference
protocol: grid
base:
  system: {n: 948, lx: 47, seed: 4444}
  friction: {model: clm, fcl: 0.1}
  control: {mode: pressure, J: 1.0e-4}
  run: {strain: 2, target_rel_error: 0, settle_strain: 0.5}
values:
  run.dt_factor: [0.1]
  run.strain: [3]
  system.seed: [4444, 4445]
