# Low-J regime: time step, dt = dt_factor min zeta_i / k_n, up to the default and past it.
family: accuracy_low_J_dt
protocol: grid
base:
  system: {n: 948, lx: 47, seed: 4343}
  friction: {model: clm, fcl: 0.1}
  control: {mode: pressure, J: 1.0e-3}
  run: {strain: 20, target_rel_error: 0, settle_strain: 0.5}
values:
  run.dt_factor: [0.2, 0.4, 0.5]
