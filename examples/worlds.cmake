lirf_example(worlds_tour worlds_tour.cpp)
target_link_libraries(worlds_tour PRIVATE lirf::envs)
if(LIRF_BUILD_TESTS)
  include(${PROJECT_SOURCE_DIR}/tests/browser/browser.cmake)  # its replay pages in headless Chromium
endif()

# The paper's experiments, each a short program on the protocol (lirf/experiment/): the main
# job (LIRF on the door), the door-closing control task, block stacking, valve screwing.
set(_lirf_experiments door_locking door_closing valve_screwing block_stacking)
foreach(_exp ${_lirf_experiments})
  lirf_example(${_exp} ${_exp}.cpp)
  target_link_libraries(${_exp} PRIVATE lirf::envs lirf_build_info)
endforeach()
# reproduce: the experiments above as one resumable sweep, and the report on them
# (docs/reproduce.md). It runs the programs as child processes and needs no Bullet itself;
# reproduce_mpi is the same program under mpirun, built when CMake finds MPI.
lirf_example(reproduce reproduce.cpp)
add_dependencies(reproduce ${_lirf_experiments})
find_package(MPI COMPONENTS CXX QUIET)
if(MPI_CXX_FOUND)
  lirf_example(reproduce_mpi reproduce.cpp)
  target_compile_definitions(reproduce_mpi PRIVATE LIRF_REPRODUCE_MPI)
  target_link_libraries(reproduce_mpi PRIVATE MPI::MPI_CXX)
  add_dependencies(reproduce_mpi ${_lirf_experiments})
endif()
if(LIRF_BUILD_TESTS)
  include(${CMAKE_CURRENT_SOURCE_DIR}/reproduce_tests.cmake)
endif()

# The blocks with a D that sees hefted weights, for one measurement (docs/results/block_stacking.md);
# built on request: cmake --build build --target block_stacking_weighed block_stacking_weighed_hefted
foreach(_variant 1 2)
  set(_t block_stacking_weighed)
  if(_variant EQUAL 2)
    set(_t block_stacking_weighed_hefted)
  endif()
  add_executable(${_t} EXCLUDE_FROM_ALL block_stacking.cpp)
  target_compile_definitions(${_t} PRIVATE LIRF_BLOCKS_VARIANT=${_variant})
  target_link_libraries(${_t} PRIVATE lirf::lirf lirf::envs lirf_build_info)
  lirf_own_target(${_t})
endforeach()

# Door locking on two frames trained with re-performs pi_T can see, for one measurement (docs/results/door_locking.md);
# built on request: cmake --build build --target door_locking_reperform
add_executable(door_locking_reperform EXCLUDE_FROM_ALL door_locking_reperform.cpp)
target_link_libraries(door_locking_reperform PRIVATE lirf::lirf lirf::envs lirf_build_info)
lirf_own_target(door_locking_reperform)

# The Manual IRF baseline on the time-aware door, from door_locking's D.
lirf_example(door_manual_irf door_manual_irf.cpp)
target_link_libraries(door_manual_irf PRIVATE lirf::envs)

# Smoke runs of the two door programs on tiny budgets (Release CI only: examples are not built
# under the sanitizers). They check that the programs run end to end and that door_manual_irf
# reads the checkpoint door_locking writes, not what either learns.
if(LIRF_BUILD_TESTS)
  set(_smoke ${CMAKE_CURRENT_BINARY_DIR}/smoke_door_locking)
  add_test(NAME example_door_locking_smoke
    COMMAND door_locking --fresh --scale 0.01 --out ${_smoke})
  set_tests_properties(example_door_locking_smoke PROPERTIES
    LABELS example FIXTURES_SETUP door_checkpoint PASS_REGULAR_EXPRESSION "door_locking vice=[0-9.]+ lirf=")
  add_test(NAME example_door_locking_names_a_bad_value
    COMMAND door_locking --scale 0 --out ${CMAKE_CURRENT_BINARY_DIR}/smoke_door_locking_bad)
  set_tests_properties(example_door_locking_names_a_bad_value PROPERTIES
    LABELS example PASS_REGULAR_EXPRESSION "^door_locking: --scale must be in \\[1e-06, 100\\] \\(got 0\\)")
  add_test(NAME example_door_locking_refuses_an_unknown_option
    COMMAND door_locking --frames 4 --out ${CMAKE_CURRENT_BINARY_DIR}/smoke_door_locking_bad)
  set_tests_properties(example_door_locking_refuses_an_unknown_option PROPERTIES
    LABELS example PASS_REGULAR_EXPRESSION "^door_locking: unknown option \\(--help lists them\\) \\(got --frames\\)")
  # The other experiments at a smoke budget, with every baseline (ten evaluation episodes: the
  # evaluation, Verify's ten iterations above all, would otherwise be most of the time).
  # door_closing runs the same protocol code as door_locking; its baselines are left out.
  set(_args_door_closing --scale 0.01)
  set(_args_valve_screwing --scale 0.02 --gt --gaifo --manual-irf)
  set(_args_block_stacking --scale 0.02 --gt --gaifo --manual-irf)
  foreach(_exp door_closing valve_screwing block_stacking)
    add_test(NAME example_${_exp}_smoke
      COMMAND ${_exp} --fresh --episodes 10 ${_args_${_exp}} --out ${CMAKE_CURRENT_BINARY_DIR}/smoke_${_exp})
    set_tests_properties(example_${_exp}_smoke PROPERTIES LABELS example
      PASS_REGULAR_EXPRESSION "${_exp} vice=[0-9.]+ lirf=[0-9.]+ lirf_verify=[0-9.]+ irf_accuracy=[0-9.]+ gaifo=[-0-9.]+ manual_irf=[-0-9.]+ gt=[-0-9.]+ threshold=[0-9.]+ lirf_verify_calibrated=[0-9.]+ irf_accuracy_calibrated=[0-9.]+ lirf_verify_platt=[0-9.]+ irf_accuracy_platt=[0-9.]+ seconds=[0-9]+")
  endforeach()
  add_test(NAME example_door_manual_irf_smoke
    COMMAND door_manual_irf --checkpoint ${_smoke}/door_locking.ckpt --steps 300)
  set_tests_properties(example_door_manual_irf_smoke PROPERTIES
    LABELS example FIXTURES_REQUIRED door_checkpoint PASS_REGULAR_EXPRESSION "door_manual_irf lirf=[0-9.]+ ")

  # Bad command lines of the other Bullet programs: one line naming the program and the option,
  # and a non-zero exit status (issue 19.6, 19.10).
  set(_bad ${CMAKE_CURRENT_BINARY_DIR}/bad_command_lines)
  add_test(NAME example_worlds_tour_names_a_bad_seed COMMAND worlds_tour --seed abc --out ${_bad}/worlds_tour)
  set_tests_properties(example_worlds_tour_names_a_bad_seed PROPERTIES
    LABELS example PASS_REGULAR_EXPRESSION "^worlds_tour: --seed needs an integer \\(got abc\\)")
  add_test(NAME example_worlds_tour_fails_on_a_bad_seed COMMAND worlds_tour --seed abc --out ${_bad}/worlds_tour)
  set_tests_properties(example_worlds_tour_fails_on_a_bad_seed PROPERTIES LABELS example WILL_FAIL TRUE)
  add_test(NAME example_worlds_tour_refuses_an_unknown_option COMMAND worlds_tour --bogus --out ${_bad}/worlds_tour)
  set_tests_properties(example_worlds_tour_refuses_an_unknown_option PROPERTIES
    LABELS example PASS_REGULAR_EXPRESSION "^worlds_tour: unknown option \\(--help lists them\\) \\(got --bogus\\)")
  add_test(NAME example_door_manual_irf_caps_the_budget
    COMMAND door_manual_irf --steps 100000000000 --checkpoint ${_bad}/no_such.ckpt)
  set_tests_properties(example_door_manual_irf_caps_the_budget PROPERTIES
    LABELS example
    PASS_REGULAR_EXPRESSION "^door_manual_irf: --steps must be in \\[1, 10000000\\] \\(got 100000000000\\)")
endif()
