# CLM at constant f_cl/(gammadot eta0 d), on both sides of the cusp near 300.
family: paper_clm_gd
protocol: const_fcl_gd
warm_start: along J descending
base:
  system: {n: 948, lx: 47}
  contact: {kn: 2000}
  # max_time, not strain, bounds a run: phi needs thousands of eta0/P (docs/physics.md)
  run: {strain: 5000, max_time: 20000, target_rel_error: 0.03, settle_strain: 0.5}
  output: {snapshot_every: 0}   # the last snapshot only: J = 0.1 shears 2000 strain
values:
  fcl_gd: [30, 100, 300, 1000, 3000]
  J: {from: 1.0e-4, to: 1.0e-1, points: 7, spacing: log}
  # Two seeds per state point, as paper_clm_pd.
  system.seed: [1, 2]
# At J = 1e-4 rkc (s = 16), as paper_clm_pd (which says why).
overrides:
  - when: {J: {min: 5.0e-5, max: 1.0e-4}}
    set: {run.integrator: rkc}
