family: x
protocol: const_fcl_pd
values:
  fcl: {from: 0.1, to: 1, points: 50}
  J: {from: 0.01, to: 0.1, points: 50}
