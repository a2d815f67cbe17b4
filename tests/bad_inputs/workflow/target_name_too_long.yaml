# A target whose default output (figures/<name>) the OS cannot create: with the
# writer's .tmp.<pid> suffix the file name exceeds NAME_MAX.
workflow: w
targets:
  tttttttttttttttttttttttttttttttttttttttttttttttttttttttttttttttttttttttttttttttttttttttttttttttttttttttttttttttttttttttttttttttttttttttttttttttttttttttttttttttttttttttttttttttttttttttttttttttttttttttttttttttttttttttttttttttttttttttttttttttttttttttttt: {figure: plot.py}
