family: x
protocol: const_phi
warm_start: along J
values:
  phi: 0.5
  rate: 0.1
