# reproduce's tests (label `sweep`): its command line, and the sweep on the real programs at a
# budget of seconds per cell (tests/sweep/sweep_test.sh): --jobs 1 makes the reference run
# directories, --jobs 2, mpirun -np 2 and a killed-and-rerun sweep must give the same bytes.
set(_sweep_script ${PROJECT_SOURCE_DIR}/tests/sweep/sweep_test.sh)
set(_sweep_work ${CMAKE_CURRENT_BINARY_DIR}/sweep_tests)
set(_sweep_bin $<TARGET_FILE_DIR:reproduce>)

add_test(NAME reproduce_sweep_reference COMMAND bash ${_sweep_script} reference ${_sweep_bin} ${_sweep_work})
set_tests_properties(reproduce_sweep_reference PROPERTIES LABELS sweep FIXTURES_SETUP sweep_reference)
add_test(NAME reproduce_sweep_jobs_2_matches COMMAND bash ${_sweep_script} jobs ${_sweep_bin} ${_sweep_work} 2)
add_test(NAME reproduce_sweep_kill_and_resume COMMAND bash ${_sweep_script} kill ${_sweep_bin} ${_sweep_work})
add_test(NAME reproduce_sweep_slurm_task_runs_its_cell COMMAND bash ${_sweep_script} slurm ${_sweep_bin} ${_sweep_work})
add_test(NAME reproduce_sweep_adds_a_baseline_later COMMAND bash ${_sweep_script} add_method ${_sweep_bin} ${_sweep_work})
set(_sweep_tests reproduce_sweep_jobs_2_matches reproduce_sweep_kill_and_resume reproduce_sweep_slurm_task_runs_its_cell
                 reproduce_sweep_adds_a_baseline_later)
if(TARGET reproduce_mpi)
  add_test(NAME reproduce_sweep_mpi_matches
    COMMAND bash ${_sweep_script} mpi ${_sweep_bin} ${_sweep_work} ${MPIEXEC_EXECUTABLE})
  list(APPEND _sweep_tests reproduce_sweep_mpi_matches)
endif()
# They share the reference and the machine's two cores: one at a time.
set_tests_properties(${_sweep_tests} PROPERTIES LABELS sweep FIXTURES_REQUIRED sweep_reference RESOURCE_LOCK sweep)
set_tests_properties(reproduce_sweep_reference PROPERTIES RESOURCE_LOCK sweep)

# The report from the reference's run directories: block stacking's three plots (the verify
# budget, the curves, the IRF's training) where gnuplot is installed.
add_test(NAME reproduce_report_from_run_directories COMMAND reproduce --report ${_sweep_work}/reference)
set_tests_properties(reproduce_report_from_run_directories PROPERTIES LABELS sweep FIXTURES_REQUIRED sweep_reference
  PASS_REGULAR_EXPRESSION "^report: .*report.md and report.csv from 4 of 4 runs(, 3 plots|, no gnuplot: no plots)\n")

# The command line: a dry run lists the cells with their cost; bad grids name the item.
add_test(NAME reproduce_dry_run_lists_cells
  COMMAND reproduce --worlds door_locking,valve_screwing --seeds 1-5 --dry-run --out ${_sweep_work}/dry)
set_tests_properties(reproduce_dry_run_lists_cells PROPERTIES LABELS sweep
  PASS_REGULAR_EXPRESSION "valve_screwing/scale-1/seed-0005 +fresh .*10 cells, 10 to run")
add_test(NAME reproduce_names_an_unknown_world COMMAND reproduce --worlds door_locking,doorlocking --dry-run)
set_tests_properties(reproduce_names_an_unknown_world PROPERTIES LABELS sweep
  PASS_REGULAR_EXPRESSION "^reproduce: sweep grid: unknown world .* \\(got doorlocking\\)")
add_test(NAME reproduce_names_a_bad_seed_list COMMAND reproduce --worlds door_locking --seeds 3-1 --dry-run)
set_tests_properties(reproduce_names_a_bad_seed_list PROPERTIES LABELS sweep
  PASS_REGULAR_EXPRESSION "^reproduce: sweep grid: seeds: a range must ascend \\(got 3-1\\)")
add_test(NAME reproduce_fails_on_an_unknown_method COMMAND reproduce --worlds door_locking --methods lirf,vise --dry-run)
set_tests_properties(reproduce_fails_on_an_unknown_method PROPERTIES LABELS sweep WILL_FAIL TRUE)
