# The D-family: f_cl/(P d) = D (J/J0)^-alpha, J0 = 0.001, D = 1.
# J avoids J0 itself: there every alpha gives f_cl/(P d) = D, the same run.
family: paper_d_family
protocol: d_family
base:
  system: {n: 948, lx: 47}
  contact: {kn: 2000}
  # max_time, not strain, bounds a run: phi needs thousands of eta0/P (docs/physics.md)
  run: {strain: 5000, max_time: 20000, target_rel_error: 0.03, settle_strain: 0.5}
  output: {snapshot_every: 0}   # the last snapshot only: J = 0.1 shears 2000 strain
values:
  D: 1
  J0: 1.0e-3
  alpha: [-2, -1.5, -0.5, 0.5, 1]
  J: [1.0e-4, 3.0e-4, 2.0e-3, 5.0e-3, 1.0e-2, 3.0e-2, 1.0e-1]
  # Two seeds per state point, as paper_clm_gd.
  system.seed: [1, 2]
# At J = 1e-4 rkc (s = 16), as paper_clm_pd (which says why).
overrides:
  - when: {J: {min: 5.0e-5, max: 1.0e-4}}
    set: {run.integrator: rkc}
