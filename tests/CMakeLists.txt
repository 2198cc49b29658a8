find_package(doctest REQUIRED)
include(doctest)

# One doctest executable per test file; each TEST_CASE becomes a CTest test.
# Test names must not contain commas, semicolons or brackets: doctest's --test-case filter
# splits on commas and CMake's list parsing trips over the others.
add_library(lirf_doctest_main OBJECT doctest_main.cpp)
target_link_libraries(lirf_doctest_main PUBLIC doctest::doctest)
lirf_own_target(lirf_doctest_main)

function(lirf_test name)
  cmake_parse_arguments(T "" "" "LIBS;LABELS" ${ARGN})
  add_executable(${name} ${T_UNPARSED_ARGUMENTS})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE lirf::lirf lirf_doctest_main doctest::doctest ${T_LIBS})
  lirf_own_target(${name})
  if(T_LABELS)
    doctest_discover_tests(${name} PROPERTIES LABELS "${T_LABELS}")
  else()
    doctest_discover_tests(${name})
  endif()
endfunction()

lirf_test(test_core test_core.cpp)
lirf_test(test_concepts test_concepts.cpp)
lirf_test(test_success_guard test_success_guard.cpp)
lirf_test(test_pendulum test_pendulum.cpp)
lirf_test(test_io test_io.cpp support/allocation_peak.cpp)
lirf_test(test_nn test_nn.cpp)
# The checkpoint reader's seeded mutation fuzzer: a fixed number of inputs (bounded time) in
# every build CI makes, the sanitizer build included.
lirf_test(test_fuzz_checkpoint fuzz/checkpoint_mutations.cpp support/allocation_peak.cpp LABELS fuzz)
lirf_test(test_sac test_sac.cpp support/allocation_counter.cpp)
lirf_test(test_exploration_noise test_exploration_noise.cpp support/allocation_counter.cpp)
# The LIRF stages: one test file per header of include/lirf/reward/ (and rl/rollout.hpp).
lirf_test(test_rollout test_rollout.cpp support/allocation_counter.cpp)
lirf_test(test_testing test_testing.cpp)
lirf_test(test_classifier test_classifier.cpp)
lirf_test(test_vice test_vice.cpp support/allocation_counter.cpp)
lirf_test(test_negatives test_negatives.cpp)
lirf_test(test_irf test_irf.cpp)
lirf_test(test_probe test_probe.cpp)
lirf_test(test_task_reward test_task_reward.cpp support/allocation_counter.cpp)
lirf_test(test_verify test_verify.cpp)
lirf_test(test_threshold test_threshold.cpp)
lirf_test(test_verdict_calibration test_verdict_calibration.cpp)
lirf_test(test_gt_reward test_gt_reward.cpp)
lirf_test(test_gaifo test_gaifo.cpp)
lirf_test(test_irf_refresh test_irf_refresh.cpp)
lirf_test(test_checkpointing test_checkpointing.cpp)
lirf_test(test_pipeline test_pipeline.cpp)
lirf_test(test_experiment test_experiment.cpp)
lirf_test(test_statistics test_statistics.cpp)
lirf_test(test_sweep test_sweep.cpp)
lirf_test(test_reward_learning test_reward_learning.cpp LABELS learning)
lirf_test(test_sac_learning test_sac_learning.cpp LABELS learning)

# Compile-fail tests: each source in compile_fail/ holds one mistake a user could make; it must
# not compile, its first error must be at the use and explained by the lirf concept named here,
# and with the mistake fixed (LIRF_COMPILE_FAIL_FIXED) it must compile. They only parse
# (-fsyntax-only), a few seconds each, so they run in every configuration, sanitizers included.
# The wording they read is GCC's.
set(_lirf_compile_fail_cases)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  set(_lirf_compile_fail_cases "world_missing_member:Environment" "policy_wrong_action:Policy|PolicyFor"
                               "classifier_wrong_size:Classifier")
endif()
foreach(_case IN LISTS _lirf_compile_fail_cases)
  string(REPLACE ":" ";" _case "${_case}")
  list(GET _case 0 _src)
  list(GET _case 1 _concept)
  add_test(NAME compile_fail_${_src}
    COMMAND ${CMAKE_COMMAND} -DCXX=${CMAKE_CXX_COMPILER} -DSRC=${CMAKE_CURRENT_SOURCE_DIR}/compile_fail/${_src}.cpp
            -DCONCEPT=${_concept} -DLIRF_INCLUDE=${PROJECT_SOURCE_DIR}/include
            "-DINCLUDES=$<JOIN:$<TARGET_PROPERTY:Eigen3::Eigen,INTERFACE_INCLUDE_DIRECTORIES>,|>"
            -P ${CMAKE_CURRENT_SOURCE_DIR}/compile_fail/run.cmake)
  set_tests_properties(compile_fail_${_src} PROPERTIES LABELS compile_fail)
endforeach()

# The bundled Bullet worlds have their own folder.
if(TARGET lirf::envs AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/envs/CMakeLists.txt)
  add_subdirectory(envs)
endif()

# The CMake package: install into a scratch prefix and build a downstream project against it,
# and consume the source tree through add_subdirectory and FetchContent.
if(TARGET lirf::envs)
  foreach(mode find_package subdirectory fetchcontent)
    add_test(NAME package_${mode}
      COMMAND ${CMAKE_COMMAND} -DMODE=${mode} -DSRC=${PROJECT_SOURCE_DIR} -DBIN=${PROJECT_BINARY_DIR}
              -DWORK=${CMAKE_CURRENT_BINARY_DIR}/package_${mode} -P ${CMAKE_CURRENT_SOURCE_DIR}/package/run.cmake)
    set_tests_properties(package_${mode} PROPERTIES LABELS package)
  endforeach()
  # envs is optional: a core-only consumer finds an installed lirf where Bullet cannot be found.
  add_test(NAME package_without_bullet
    COMMAND ${CMAKE_COMMAND} -DSRC=${PROJECT_SOURCE_DIR} -DBIN=${PROJECT_BINARY_DIR}
            -DWORK=${CMAKE_CURRENT_BINARY_DIR}/package_without_bullet
            -P ${CMAKE_CURRENT_SOURCE_DIR}/package/without_bullet.cmake)
  set_tests_properties(package_without_bullet PROPERTIES LABELS package)
endif()
