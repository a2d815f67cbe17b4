family: x
protocol: d_family
values:
  D: 1
  J0: 0.001
  J: 0.01
