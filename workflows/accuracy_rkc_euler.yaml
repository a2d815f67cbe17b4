# The rkc accuracy chart (workflows/accuracy_rkc.yaml): the reference: explicit Euler at the default dt_factor 0.4.
# One scene per (friction rule, J, seed), the same in every family of the chart.
family: accuracy_rkc_euler
protocol: grid
base:
  system: {n: 400, lx: 16}
  friction: {mu: 1, fcl: 1}
  control: {mode: pressure}
  # 10 strain at J = 1e-3, 2 (max_time) at 1e-4: thousands of eta0/P each
  run: {strain: 10, max_time: 20000, target_rel_error: 0, settle_strain: 0.5}
  output: {snapshot_every: 0}
values:
  friction.model: [frictionless, constant, clm]
  control.J: [1.0e-3, 1.0e-4]
  system.seed: [1, 2]
