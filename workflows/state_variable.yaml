# Is chi_f (frictional contacts / contacts) the state variable that makes a CLM
# suspension comparable to a binary mixture, as the paper's Eq. 4 assumes? Under the
# CLM the frictional contacts are the strongest ones, in a binary mix a random subset.
# These runs measure both chi_f and chi_f_force (normal force on frictional contacts /
# on all contacts); the figure compares the CLM viscosity with the binary law
# (fits/binary.json of paper.yaml) at the measured chi_f and at the binary chi_f that
# has the same chi_f_force. About 1 CPU hour:
#   dst make workflows/state_variable.yaml -j 2
workflow: state_variable
slurm: {time: "24:00:00", memory: 2G, runs_per_task: 1, max_parallel: 64}
targets:
  binary: {family: state_variable_binary.yaml}
  clm: {family: state_variable_clm.yaml}
