# The rkc chart at J = 1e-5 (workflows/accuracy_rkc_low.yaml), frictionless and mu = 1: s24.
family: accuracy_rkc_low_ref_s24
protocol: grid
base:
  system: {n: 400, lx: 16}
  friction: {mu: 1}
  control: {mode: pressure, J: 1.0e-5}
  # one strain (1e5 eta0/P): what the budget allows at this J for Euler
  run: {strain: 1, target_rel_error: 0, settle_strain: 0.02, integrator: rkc, rkc_stages: 24, rkc_damping: 2}
  output: {snapshot_every: 0}
values:
  friction.model: [frictionless, constant]
  system.seed: [1, 2]
