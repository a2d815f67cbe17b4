initial:
  from: no_such_run.h5
