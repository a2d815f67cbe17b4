# Time step: dt = dt_factor min zeta_i / k_n, up to past the stability limit (0.48 in the
# worst scene seen; 0.6 still ran here, so 0.8 and 1.0, the largest IsValid allows, probe it).
# 0.02, below the reference's 0.05, checks that the reference has converged in dt.
family: accuracy_dt
protocol: grid
base:
  system: {n: 948, lx: 47, seed: 4242}
  friction: {model: clm, fcl: 0.1}
  control: {mode: pressure, J: 1.0e-2}
  run: {strain: 20, target_rel_error: 0, settle_strain: 0.5}
values:
  run.dt_factor: [0.02, 0.1, 0.2, 0.3, 0.4, 0.45, 0.5, 0.6, 0.8, 1.0]
