# The rkc chart at J = 1e-2 (workflows/accuracy_rkc_high.yaml): s16.
family: accuracy_rkc_high_s16
protocol: grid
base:
  system: {n: 400, lx: 16}
  friction: {mu: 1, fcl: 1}
  control: {mode: pressure, J: 1.0e-2}
  # 50 strain = 5000 eta0/P: the gap's fluctuations need thousands of eta0/P
  run: {strain: 50, target_rel_error: 0, settle_strain: 0.5, integrator: rkc, rkc_stages: 16, rkc_damping: 2}
  output: {snapshot_every: 0}
values:
  friction.model: [frictionless, constant, clm]
  system.seed: [1, 2]
