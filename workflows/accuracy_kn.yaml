# Stiffness k_n/P (2000 is in accuracy_dt): how far phi and eta move towards hard disks.
family: accuracy_kn
protocol: grid
base:
  system: {n: 948, lx: 47, seed: 4242}
  friction: {model: clm, fcl: 0.1}
  control: {mode: pressure, J: 1.0e-2}
  run: {strain: 20, target_rel_error: 0, settle_strain: 0.5}
values:
  contact.kn: [500, 1000, 5000]
