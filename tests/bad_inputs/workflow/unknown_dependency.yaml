workflow: w
targets:
  fit: {fit: binary, tables: [binray]}
