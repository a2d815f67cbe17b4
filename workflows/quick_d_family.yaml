# The D-family f_cl/(P d) = D (J/J0)^-alpha with J0 = 0.001, D = 1.
family: quick_d_family
protocol: d_family
base:
  system: {n: 240, lx: 16}
  run: {strain: 4, checkpoint_every: 1, undrained_settle_time: 500}  # CI-sized: a quarter of the default undrained settle
  output: {snapshot_every: 0}
values:
  D: 1
  J0: 1.0e-3
  alpha: [-1, 0.5]
  J: [1.0e-2, 1.0e-1]
