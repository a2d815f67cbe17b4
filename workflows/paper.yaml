# Every simulation of the paper, its fits and figures. Do not run on a laptop:
#   dst make workflows/paper.yaml -n --explain     # what would run, and why
workflow: paper
results: results   # the committed folder (relative to the current directory: run from the repository's root)
slurm:
  time: "24:00:00"
  memory: 2G
  runs_per_task: 1
  max_parallel: 64
targets:
  const_phi: {family: paper_const_phi.yaml}
  const_phi_dense: {family: paper_const_phi_dense.yaml}
  const_phi_stiff: {family: paper_const_phi_stiff.yaml}
  binary: {family: paper_binary.yaml}
  references: {family: paper_references.yaml}
  clm_pd: {family: paper_clm_pd.yaml}
  # The CLM with LF_DEM's cap mu (f_n - f_cl), at some of clm_pd's state points.
  clm_shifted: {family: paper_clm_shifted.yaml}
  clm_gd: {family: paper_clm_gd.yaml}
  d_family: {family: paper_d_family.yaml}
  # Is chi_f the state variable that makes a CLM suspension comparable to a binary
  # mixture (the paper's Eq. 4)? Under the CLM the frictional contacts are the
  # strongest, in a binary mix a random subset. The seed-2 halves of binary and
  # clm_pd (the same runs) also measure chi_f_force, the share of the contact normal
  # force on frictional contacts, and are tabled on their own; figure
  # s8_state_variable compares the CLM viscosity with the binary law at the measured
  # chi_f and at the binary chi_f of equal chi_f_force.
  state_variable_binary: {family: paper_state_variable_binary.yaml}
  state_variable_clm: {family: paper_state_variable_clm.yaml}
  # The principal fit uses every J (1e-4 ... 0.1), as the paper's Fig. 1 does. Physics
  # version 1 restricted it to J <= 0.01 because its runs at J >= 0.03 were not at
  # steady pressure; version 2 settles the wall (docs/physics.md). Eq. eta-phi is a
  # law near jamming, so the fit of J <= 0.01 only is kept beside it.
  binary_fit: {fit: binary, tables: [binary], output: fits/binary.json, args: [--allow-undetermined]}
  binary_fit_low_J: {fit: binary, tables: [binary], output: fits/binary_low_J.json, args: [--max-J, "0.01", --allow-undetermined]}
  # chi_f(f_cl/Pd, J) is fitted per f_cl/Pd group, as the paper fits it (Fig. S3a): on
  # the constant-f_cl/Pd family; the constant-f_cl/(gammadot eta0 d) runs test it.
  clm_fit: {fit: clm, tables: [clm_pd], binary_fit: binary_fit, output: fits/clm.json, args: [--skip-invalid-rows, --allow-undetermined]}
  # The two CLM protocols at the values the runs use (the report compares them, bands included).
  flow_curves_pd: {predict: const_fcl_pd, fit: clm_fit, output: predictions/const_fcl_pd.csv, args: [--fcl, "0.01,0.03,0.1,0.3,1,3"]}
  flow_curves_gd: {predict: const_fcl_gd, fit: clm_fit, output: predictions/const_fcl_gd.csv, args: [--fcl-gd, "30,100,300,1000,3000"]}
  flow_curves_d: {predict: d_family, fit: clm_fit, output: predictions/d_family.csv, args: [--alpha, "-2,-1.5,-0.5,0.5,1", --D, "1", --J0, "1e-3"]}
  flow_curves_d_frictional: {predict: d_family, fit: clm_fit, output: predictions/d_family_frictional.csv, args: [--alpha, "0", --D, "0"]}
  flow_curves_d_frictionless: {predict: d_family, fit: clm_fit, output: predictions/d_family_frictionless.csv, args: [--alpha, "0", --D, "inf"]}
  # Which state points would narrow the two-stage b_m and b_k intervals most per CPU
  # hour if they got one more seed replica (a Fisher estimate from the binary fit,
  # scripts/replica_plan.py): remade whenever the binary table or its fit changes.
  # The table has every J of the family now (down to 1e-5), so there is no --new-J:
  # "3e-5" there was not the grid's 3.16227766017e-05, and the plan counted that row
  # twice. 10 CPU hours: what is left of the paper issue's budget of new runs.
  replica_plan:
    figure: ../scripts/replica_plan.py
    inputs: [binary, binary_fit]
    output: replica_plan
    args: [--budget-hours, "10"]
  # The figures draw what exists (a missing fit or prediction skips its figure, listed
  # in manifest.json). They list the CLM fit and the predictions as inputs so that a
  # refit redraws them; where the binary combination laws are undetermined the fits
  # use the per-quantity fallbacks of docs/fitting.md, so these targets always build.
  figures:
    figure: ../scripts/figures/paper.py
    inputs: [const_phi, const_phi_dense, const_phi_stiff, binary, references, clm_pd, clm_gd, d_family, binary_fit, clm_fit,
             state_variable_binary, state_variable_clm,
             flow_curves_gd, flow_curves_d, flow_curves_d_frictional, flow_curves_d_frictionless]
    output: figures/paper
