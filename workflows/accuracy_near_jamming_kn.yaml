# Stiffness near jamming: k_n/P = 1000 and 5000 (the default is 2000).
family: accuracy_near_jamming_kn
protocol: grid
base:
  system: {n: 948, lx: 47, seed: 4444}
  friction: {model: clm, fcl: 0.1}
  control: {mode: pressure, J: 1.0e-4}
  run: {strain: 2, target_rel_error: 0, settle_strain: 0.5}
values:
  contact.kn: [1000, 5000]
