# A family name longer than a file name may be (NAME_MAX): its table folder could
# never be created. Refused at check time, not after the runs.
family: ffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffff
protocol: grid
values:
  system.seed: 1
