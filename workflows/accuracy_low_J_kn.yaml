# Low-J regime: stiffness k_n/P (the hard-disk limit), at the default dt_factor.
family: accuracy_low_J_kn
protocol: grid
base:
  system: {n: 948, lx: 47, seed: 4343}
  friction: {model: clm, fcl: 0.1}
  control: {mode: pressure, J: 1.0e-3}
  run: {strain: 20, target_rel_error: 0, settle_strain: 0.5}
values:
  contact.kn: [1000, 5000]
