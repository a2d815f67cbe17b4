# Constant area fraction, volume control: a short version of the paper's
# phi = 0.43 ... 0.76 series (the rate is gammadot eta0 d / f_cl).
family: quick_const_phi
protocol: const_phi
base:
  system: {n: 240, lx: 16}
  run: {strain: 4, checkpoint_every: 1}
  output: {snapshot_every: 0}
  friction: {model: clm}
values:
  phi: [0.54, 0.76]
  rate: [3.0e-3, 1.0e-2]   # at rate 0.1 and phi 0.76 the soft CI-sized contacts blow up
