family: x
protocol: const_fcl_gd
values:
  fcl_gd: -5
  J: 0.1
