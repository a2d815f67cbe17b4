family: x
protocol: const_phi
values:
  phi: 0.5
  rate: 0.1
  J: 0.1
