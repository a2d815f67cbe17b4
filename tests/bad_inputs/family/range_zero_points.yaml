family: x
protocol: const_fcl_pd
values:
  fcl: 0.1
  J: {from: 0.01, to: 0.1, points: 0}
