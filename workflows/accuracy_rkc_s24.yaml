# The rkc accuracy chart (workflows/accuracy_rkc.yaml): rkc with s = 24 stages, between the default 16 and 32: the step grows 2.25-fold over s = 16 (beta ~ s^2) for 1.5x the evaluations per step.
# One scene per (friction rule, J, seed), the same in every family of the chart.
family: accuracy_rkc_s24
protocol: grid
base:
  system: {n: 400, lx: 16}
  friction: {mu: 1, fcl: 1}
  control: {mode: pressure}
  # 10 strain at J = 1e-3, 2 (max_time) at 1e-4: thousands of eta0/P each
  run: {strain: 10, max_time: 20000, target_rel_error: 0, settle_strain: 0.5, integrator: rkc, rkc_stages: 24, rkc_damping: 2}
  output: {snapshot_every: 0}
values:
  friction.model: [frictionless, constant, clm]
  control.J: [1.0e-3, 1.0e-4]
  system.seed: [1, 2]
