# Time step near jamming: dt_factor 0.1, 0.2, 0.4 (the default), 0.5, each for 2 strain.
# 0.1 is the reference's time step over the others' strain: beside the 3-strain
# reference it separates the effect of dt from that of the run's length. Two seeds
# (replicas: each row is their mean, its error the larger of the runs' and their
# spread's): the first chart, one seed, had phi falling with dt by 0.003 (2.7 sigma).
family: accuracy_near_jamming_dt
protocol: grid
base:
  system: {n: 948, lx: 47, seed: 4444}
  friction: {model: clm, fcl: 0.1}
  control: {mode: pressure, J: 1.0e-4}
  run: {strain: 2, target_rel_error: 0, settle_strain: 0.5}
values:
  run.dt_factor: [0.1, 0.2, 0.4, 0.5]
  system.seed: [4444, 4445]
