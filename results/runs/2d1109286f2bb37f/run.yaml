contact:
  kn: 2000
  kt_over_kn: 0.5
control:
  J: 0.01
  mode: pressure
  phi: 0.76
  rate: 0.01
friction:
  fcl: 0.1
  frictional_fraction: 0.5
  model: clm
  mu: 1
initial:
  from: ""
output:
  snapshot_every: 5
  velocity_bins: 20
run:
  checkpoint_every: 1
  dt_factor: 1
  integrator: euler
  max_displacement: 0.002
  max_overlap: 0.1
  max_time: 0
  min_measure_time: 2000
  rkc_damping: 2
  rkc_stages: 16
  sample_every: 0.01
  settle_strain: 0.5
  settle_time: 1500
  strain: 20
  target_phi_error: 0.001
  target_rel_error: 0
  threads: 1
  transient: -1
  undrained_settle_time: 2000
system:
  excluded_layers: 5
  lx: 47
  n: 948
  polydispersity: 0.5
  seed: 4242
