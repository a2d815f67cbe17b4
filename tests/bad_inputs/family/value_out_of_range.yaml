family: x
protocol: const_phi
values:
  phi: [0.5, 0.97]
  rate: 0.1
