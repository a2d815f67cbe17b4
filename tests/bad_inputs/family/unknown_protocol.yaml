family: x
protocol: spiral
values:
  J: 0.1
