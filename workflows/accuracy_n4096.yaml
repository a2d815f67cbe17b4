# Finite size: N = 4096 at the reference aspect ratio (Lx grows as sqrt N).
family: accuracy_n4096
protocol: grid
base:
  system: {n: 4096, lx: 97.7, seed: 4242}
  friction: {model: clm, fcl: 0.1}
  control: {mode: pressure, J: 1.0e-2}
  run: {strain: 20, target_rel_error: 0, settle_strain: 0.5}
values:
  run.dt_factor: [0.4]
