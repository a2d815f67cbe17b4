# Low-J regime (J = 1e-3, phi ~ 0.76, 0.03 below phic of the frictional limit): the
# converged reference, dt_factor 0.1 (a quarter of the default) and 30 strain. Cheaper
# than the J = 1e-2 reference (dt_factor 0.05, 40 strain) because each strain costs 10x.
family: accuracy_low_J_reference
protocol: grid
base:
  system: {n: 948, lx: 47, seed: 4343}
  friction: {model: clm, fcl: 0.1}
  control: {mode: pressure, J: 1.0e-3}
  run: {strain: 20, target_rel_error: 0, settle_strain: 0.5}
values:
  run.dt_factor: [0.1]
  run.strain: [30]
