# A box no machine can hold: the wall rows alone would be 2e200 disks. Refused by
# `dst check` with the estimate, not by bad_alloc 13 s into the run. (With the
# default excluded layers, the band check refuses it first: no gap to measure in.)
system:
  lx: 1e200
  excluded_layers: 0
