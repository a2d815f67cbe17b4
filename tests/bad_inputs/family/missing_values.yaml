family: x
protocol: binary
