# Constant area fraction, volume control: a short version of the paper's
# phi = 0.43 ... 0.76 series (the rate is gammadot eta0 d / f_cl).
family: quick_const_phi
protocol: const_phi
base:
  system: {n: 240, lx: 16}
  # volume control: k_n is in f_cl/d; dense runs at high rate reach P ~ 30 f_cl/d,
  # so k_n = 2e4 keeps k_n/P above ~600
  contact: {kn: 2.0e4}
  run: {strain: 4, checkpoint_every: 1, undrained_settle_time: 500}  # CI-sized: a quarter of the default undrained settle
  output: {snapshot_every: 0}
  friction: {model: clm}
values:
  phi: [0.54, 0.76]
  rate: [1.0e-2, 1.0e-1]   # slower rates cost ~1/rate steps per strain at this k_n
