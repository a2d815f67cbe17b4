family: x
protocol: const_fcl_pd
values:
  fcl: {from: 0, to: 1, points: 3, spacing: log}
  J: 0.1
