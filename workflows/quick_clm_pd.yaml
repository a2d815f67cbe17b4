# CLM at fixed f_cl/(P d), each J warm-started from the next larger J.
family: quick_clm_pd
protocol: const_fcl_pd
warm_start: along J
base:
  system: {n: 240, lx: 16}
  run: {strain: 4, checkpoint_every: 1, undrained_settle_time: 500}  # CI-sized: a quarter of the default undrained settle
  output: {snapshot_every: 0}
values:
  fcl: [0.1, 1]
  J: [1.0e-2, 1.0e-1]
