# The CLM with LF_DEM's Coulomb cap mu (f_n - f_cl) instead of the paper's mu f_n
# (friction.model: clm_shifted, docs/physics.md) at paper_clm_pd state points:
# f_cl/(P d) = 0.1 and 1, J = 1e-2 ... 1e-3, both seeds. Each run beside the
# paper_clm_pd run of the same state point, and both against the binary law at their
# measured chi_f, says how much of the CLM's excess over the binary law the jump of
# the cap at f_cl makes (results/README.md, "The LF_DEM cap"; issue 20).
family: paper_clm_shifted
protocol: grid
base:
  system: {n: 948, lx: 47}
  contact: {kn: 2000}
  control: {mode: pressure}
  friction: {model: clm_shifted}
  run: {strain: 5000, max_time: 20000, target_rel_error: 0.03, settle_strain: 0.5}
  output: {snapshot_every: 0}
values:
  friction.fcl: [0.1, 1]
  # the J of paper_clm_pd's range (12 significant digits), so the state points pair
  control.J: [1.0e-2, 3.16227766017e-3, 1.0e-3]
  system.seed: [1, 2]
