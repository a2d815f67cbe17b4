# CLM at fixed f_cl/(gammadot eta0 d), on both sides of the cusp near 300.
family: quick_clm_gd
protocol: const_fcl_gd
base:
  system: {n: 240, lx: 16}
  run: {strain: 4, checkpoint_every: 1, undrained_settle_time: 500}  # CI-sized: a quarter of the default undrained settle
  output: {snapshot_every: 0}
values:
  fcl_gd: [30, 300]
  J: [1.0e-2, 1.0e-1]
