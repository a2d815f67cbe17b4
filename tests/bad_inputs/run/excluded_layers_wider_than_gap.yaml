system:
  excluded_layers: 1000
