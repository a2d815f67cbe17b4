# A valid family the workflow catalogue entries refer to (not itself a bad input:
# the catalogue's glob takes <kind>/*.yaml only).
family: small
protocol: grid
values:
  system.seed: [1, 2]
