# Small enough for CI: every protocol end to end in a few minutes on 2 cores.
#   dst make workflows/quick.yaml -j 2
# Its data go to results-quick/ (below the current directory), never into the
# committed results/; --results DIR overrides it.
workflow: quick
results: results-quick/
slurm:
  time: "00:10:00"
  memory: 1G
  runs_per_task: 4
  max_parallel: 2
targets:
  const_phi: {family: quick_const_phi.yaml}
  binary: {family: quick_binary.yaml}
  clm_pd: {family: quick_clm_pd.yaml}
  clm_gd: {family: quick_clm_gd.yaml}
  d_family: {family: quick_d_family.yaml}
  references: {family: quick_references.yaml}
  # CI-sized data (small N, J >= 1e-2) rarely determine the binary laws: the fit
  # says so in its FIT.json and the figures draw the data without fitted curves.
  binary_fit: {fit: binary, tables: [binary], output: fits/quick_binary.json, args: [--allow-undetermined]}
  figures:
    figure: ../scripts/figures/quick.py
    inputs: [const_phi, binary, clm_pd, clm_gd, d_family, references, binary_fit]
    output: figures/quick
