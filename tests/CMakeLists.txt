# Integration tests: the dst binary end to end, bad-input catalogue.

# Every tests/bad_inputs/<kind>/NAME.yaml must make `dst check` exit 2 with the
# text of NAME.expected; one ctest per file so a failure names its input.
file(GLOB DST_BAD_INPUTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bad_inputs/*/*.yaml)
foreach(BAD_INPUT IN LISTS DST_BAD_INPUTS)
  get_filename_component(NAME ${BAD_INPUT} NAME_WE)
  get_filename_component(DIR ${BAD_INPUT} DIRECTORY)
  get_filename_component(KIND ${DIR} NAME)
  add_test(NAME bad_input.${KIND}.${NAME}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/bad_inputs/check_one.sh $<TARGET_FILE:dst> ${DIR} ${NAME})
  # A hang is a failure too (yaml-cpp 0.7 loops on some malformed streams).
  set_tests_properties(bad_input.${KIND}.${NAME} PROPERTIES LABELS integration TIMEOUT 60)
endforeach()

# dst make / status end to end with the fake runner (tests/fake_runner).
foreach(SCENARIO quick_workflow change_one_value killed_run blow_up concurrent stale_claim empty_claim live_claim_status hangup bad_input figure_target interrupted killed_make real_engine replicas shared_run_families status_long_name older_physics_table force_runs find_runs dag explain_changes warm_start_inputs target_error_warning clean_superseded broken_folder
                 results_folder fit_stamp_portable clone_up_to_date where longer_runs points cost_estimate end_states end_states_real)
  add_test(NAME sweep_make.${SCENARIO}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/sweep/make_scenarios.sh $<TARGET_FILE:dst> ${CMAKE_SOURCE_DIR} ${SCENARIO})
  set_tests_properties(sweep_make.${SCENARIO} PROPERTIES LABELS integration TIMEOUT 300)
endforeach()

# The Slurm backend against a one-machine Slurm the test starts itself (as root);
# skipped (77) where slurmctld/slurmd/munge are not installed.
add_test(NAME sweep_slurm COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm/slurm_test.sh $<TARGET_FILE:dst> ${CMAKE_SOURCE_DIR})
set_tests_properties(sweep_slurm PROPERTIES LABELS slurm SKIP_RETURN_CODE 77 TIMEOUT 600 RUN_SERIAL TRUE)
# A task scancel'ed mid-run (~1 min) and a task killed by its --time 1 limit (~4 min):
# the run is not done, a resubmission completes it. Label `long` too (ctest -LE long skips them).
foreach(SCENARIO cancel time_limit)
  add_test(NAME sweep_slurm.${SCENARIO}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm/slurm_test.sh $<TARGET_FILE:dst> ${CMAKE_SOURCE_DIR} ${SCENARIO})
  set_tests_properties(sweep_slurm.${SCENARIO} PROPERTIES LABELS "slurm;long" SKIP_RETURN_CODE 77 TIMEOUT 900 RUN_SERIAL TRUE)
endforeach()

# dst run killed with SIGKILL >= 10 times and resumed gives the straight run's summary.
add_test(NAME reliability.kill_resume COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/reliability/kill_resume.sh $<TARGET_FILE:dst>)
set_tests_properties(reliability.kill_resume PROPERTIES LABELS integration TIMEOUT 600)

# The replica planner's Fisher estimate reproduces the fitter's two-stage b errors.
add_test(NAME paper.replica_plan
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/paper/replica_plan_check.py /usr/bin/python3 ${CMAKE_SOURCE_DIR}
                 $<TARGET_FILE:dst>)
set_tests_properties(paper.replica_plan PROPERTIES LABELS integration TIMEOUT 300)
# Its picks as a family's extra points: the next unused seed of each row.
add_test(NAME paper.replica_plan_points
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/paper/replica_plan_points_test.py)
set_tests_properties(paper.replica_plan_points PROPERTIES LABELS unit TIMEOUT 60
                     ENVIRONMENT "PYTHONPATH=${CMAKE_SOURCE_DIR}/python:${CMAKE_SOURCE_DIR}/scripts/figures:${CMAKE_SOURCE_DIR}/scripts")
# The physics-version comparison of the report survives the removal of the old records
# (scripts/version_change.py archives their summaries first).
add_test(NAME paper.version_change_archive
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/paper/version_change_test.py)
set_tests_properties(paper.version_change_archive PROPERTIES LABELS unit TIMEOUT 120
                     ENVIRONMENT "PYTHONPATH=${CMAKE_SOURCE_DIR}/python:${CMAKE_SOURCE_DIR}/scripts/figures:${CMAKE_SOURCE_DIR}/scripts")
# The report's verdict rules: the RMS-pull bound, the Euler accuracy tables.
add_test(NAME paper.report_sections
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/paper/report_sections_test.py)
set_tests_properties(paper.report_sections PROPERTIES LABELS unit TIMEOUT 60
                     ENVIRONMENT "PYTHONPATH=${CMAKE_SOURCE_DIR}/python:${CMAKE_SOURCE_DIR}/scripts/figures:${CMAKE_SOURCE_DIR}/scripts")
# The band sigma_yy averages to P in every committed pressure-controlled v4 run.
add_test(NAME reliability.pressure_balance
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/reliability/pressure_balance.py ${CMAKE_SOURCE_DIR}/results)
set_tests_properties(reliability.pressure_balance PROPERTIES LABELS integration SKIP_RETURN_CODE 77 TIMEOUT 120)
# Committed results regenerate from their stored configs (within errors).
add_test(NAME reliability.regenerate_committed
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/reliability/regenerate.sh $<TARGET_FILE:dst> ${CMAKE_SOURCE_DIR}/results 2)
set_tests_properties(reliability.regenerate_committed PROPERTIES LABELS integration SKIP_RETURN_CODE 77 TIMEOUT 900)

# results/README.md is what scripts/report.py makes of the committed results.
add_test(NAME reliability.report_matches_results
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/reliability/report_matches.sh /usr/bin/python3 ${CMAKE_SOURCE_DIR})
set_tests_properties(reliability.report_matches_results PROPERTIES LABELS integration TIMEOUT 300)

# The fit of the committed paper binary table (issue 6). `paper.fit_sanity` runs in
# the default suite; `paper.b_exponents` compares with the paper's b values and is
# label `paper` (make test-paper): see results/README.md for where we disagree.
add_test(NAME paper.fit_sanity COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/paper/binary_fit_checks.py
         $<TARGET_FILE:dst> ${CMAKE_SOURCE_DIR}/results sanity)
set_tests_properties(paper.fit_sanity PROPERTIES LABELS integration SKIP_RETURN_CODE 77)
add_test(NAME paper.b_exponents COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/paper/binary_fit_checks.py
         $<TARGET_FILE:dst> ${CMAKE_SOURCE_DIR}/results exponents)
set_tests_properties(paper.b_exponents PROPERTIES LABELS paper SKIP_RETURN_CODE 77)
# The lowest-J rows of the binary table: phi to 0.002 (replica spread included) and
# converged errors (issue 20; label paper: it fails until the low-J runs exist).
add_test(NAME paper.lowest_j_precision COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/paper/lowest_j_precision.py
         ${CMAKE_SOURCE_DIR}/results)
set_tests_properties(paper.lowest_j_precision PROPERTIES LABELS paper SKIP_RETURN_CODE 77)
# The D-family at alpha = 0 and -1 is the two CLM protocols: exactly as curves
# (`mapping`, default suite) and against the committed CLM data (`data`, label paper).
# Both skip (77) while no determined CLM fit is committed.
add_test(NAME paper.d_family_mapping COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/paper/d_family_checks.py
         $<TARGET_FILE:dst> ${CMAKE_SOURCE_DIR}/results mapping)
set_tests_properties(paper.d_family_mapping PROPERTIES LABELS integration SKIP_RETURN_CODE 77)
add_test(NAME paper.d_family_data COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/paper/d_family_checks.py
         $<TARGET_FILE:dst> ${CMAKE_SOURCE_DIR}/results data)
set_tests_properties(paper.d_family_data PROPERTIES LABELS paper SKIP_RETURN_CODE 77)

# Disk full and read-only folders: a clear error, a non-zero exit, earlier results intact
# (as root the read-only case runs as the user nobody; skipped (77) only if it cannot).
# Random SIGKILLs of dst make and its engines, a full disk, a flipped checkpoint
# and a truncated run file, on a small family of real runs (label soak: run by
# `make test` and .ci/run, not under the sanitizers).
add_test(NAME reliability.soak COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/reliability/soak.sh $<TARGET_FILE:dst>)
set_tests_properties(reliability.soak PROPERTIES LABELS soak TIMEOUT 400 RUN_SERIAL TRUE)

add_test(NAME reliability.disk_full COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/reliability/disk_full.sh $<TARGET_FILE:dst>)
set_tests_properties(reliability.disk_full PROPERTIES LABELS integration SKIP_RETURN_CODE 77 TIMEOUT 300)

# The figure helpers that compute (the binary chi_f of equal chi_f_force, Eq. 4 residuals).
add_test(NAME figures.dstfig COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/figures/dstfig_test.py)
set_tests_properties(figures.dstfig PROPERTIES LABELS integration)

# The Python reader (python/dst_results) against the committed table and fit and a tiny run.
add_test(NAME python.dst_results COMMAND /usr/bin/python3 ${CMAKE_SOURCE_DIR}/python/tests/dst_results_test.py
         $<TARGET_FILE:dst> ${CMAKE_SOURCE_DIR})
set_tests_properties(python.dst_results PROPERTIES LABELS integration TIMEOUT 120)
# run.h5 holds every dataset and attribute docs/run-file.md documents, with its shape and
# unit, and nothing else (a run under each control mode).
add_test(NAME run_file.layout COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/run_file/layout_test.py
         $<TARGET_FILE:dst> ${CMAKE_SOURCE_DIR})
set_tests_properties(run_file.layout PROPERTIES LABELS integration TIMEOUT 120)
# dst export: extended XYZ and LAMMPS dump read back frame by frame; bad input exits 2.
add_test(NAME export.read_back COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/export/export_test.py $<TARGET_FILE:dst>)
set_tests_properties(export.read_back PROPERTIES LABELS integration TIMEOUT 120)
# dst bench --json: every field other code reads, one time per round, the ratios to the
# smallest size taken within each round (the smallest's is 1) and the flatness (no speed judged).
add_test(NAME bench.json COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/bench/bench_json_test.py $<TARGET_FILE:dst>)
set_tests_properties(bench.json PROPERTIES LABELS integration TIMEOUT 300)
# dst plot: a PNG of a tiny run whose text fits; a missing or foreign file exits non-zero
# naming it. No PYTHONPATH: dst plot finds its script and the reader by itself.
add_test(NAME plot.run COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/plot/plot_test.py $<TARGET_FILE:dst>)
set_tests_properties(plot.run PROPERTIES LABELS integration TIMEOUT 180)
# dst show --blocking: the blocking curves give the summary's errors and flags bit for bit.
add_test(NAME show.blocking COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/show/show_blocking_test.py $<TARGET_FILE:dst>)
set_tests_properties(show.blocking PROPERTIES LABELS integration TIMEOUT 180)
add_test(NAME show.in_progress COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/show/show_in_progress_test.py $<TARGET_FILE:dst>)
set_tests_properties(show.in_progress PROPERTIES LABELS integration TIMEOUT 240)

# The Python tests import the reader (python/dst_results: the paper's constants too)
# and the figure helpers they test (scripts/figures) from this checkout, by
# PYTHONPATH rather than by editing sys.path, so tests and scripts never reach into
# each other's folders.
set_property(TEST paper.replica_plan reliability.pressure_balance reliability.report_matches_results
                  paper.fit_sanity paper.b_exponents paper.d_family_mapping paper.d_family_data paper.lowest_j_precision
                  figures.dstfig python.dst_results run_file.layout export.read_back
             APPEND PROPERTY ENVIRONMENT "PYTHONPATH=${CMAKE_SOURCE_DIR}/python:${CMAKE_SOURCE_DIR}/scripts/figures")
# Every committed figure re-rendered in a temporary folder: non-empty, all text inside
# the canvas (issue 22, "Figures a referee accepts").
add_test(NAME figures.text_fits COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/figures/text_fits.sh /usr/bin/python3 ${CMAKE_SOURCE_DIR})
set_tests_properties(figures.text_fits PROPERTIES LABELS integration TIMEOUT 300
                     ENVIRONMENT "PYTHONPATH=${CMAKE_SOURCE_DIR}/python:${CMAKE_SOURCE_DIR}/scripts/figures")

# Size limits outside tests: no source file over 600 lines, no function over 100
# (scripts/lint_sizes.py lists offenders).
add_test(NAME lint.sizes COMMAND /usr/bin/python3 ${CMAKE_SOURCE_DIR}/scripts/lint_sizes.py
         --max-file-lines 600 --max-function-lines 100 ${CMAKE_SOURCE_DIR})
add_test(NAME lint.sizes_finds_offenders COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/lint/lint_sizes_test.py)
set_tests_properties(lint.sizes lint.sizes_finds_offenders PROPERTIES LABELS unit)
# ARCHITECTURE.md names every header, every dst subcommand (hidden ones too) and
# every scripts/*.py, and no public header is used only inside its own library.
add_test(NAME lint.architecture_lists_everything
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/lint/architecture_test.py ${CMAKE_SOURCE_DIR} $<TARGET_FILE:dst>)
set_tests_properties(lint.architecture_lists_everything PROPERTIES LABELS unit)
