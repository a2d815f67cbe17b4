# The rkc chart at J = 1e-5 (workflows/accuracy_rkc_low.yaml), CLM f_cl/(P d) = 0.1 and 1: s24.
family: accuracy_rkc_low_clm_s24
protocol: const_fcl_pd
base:
  system: {n: 400, lx: 16}
  friction: {mu: 1}
  run: {strain: 1, target_rel_error: 0, settle_strain: 0.02, integrator: rkc, rkc_stages: 24, rkc_damping: 2}
  output: {snapshot_every: 0}
values:
  fcl: [0.1, 1]
  J: [1.0e-5]
  system.seed: [1, 2]
