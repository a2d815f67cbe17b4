family: x
protocol: const_fcl_pd
values:
  fcl: 0.1
  J: {from: 0.001, to: 0.1, points: 1000000000000, spacing: log}
