# Each benchmark prints a last line `NAME key=value ...`.
function(lirf_benchmark name)
  cmake_parse_arguments(B "" "" "LIBS" ${ARGN})
  add_executable(${name} ${B_UNPARSED_ARGUMENTS})
  target_link_libraries(${name} PRIVATE lirf::lirf ${B_LIBS})
  lirf_own_target(${name})
endfunction()

lirf_benchmark(sac_pendulum sac_pendulum.cpp)
lirf_benchmark(sac_update sac_update.cpp)
lirf_benchmark(kernels kernels.cpp)

if(TARGET lirf::envs)
  include(${CMAKE_CURRENT_SOURCE_DIR}/worlds.cmake)
endif()

# Bad command lines: one line naming the program and the option, and a non-zero exit status
# (issue 19.6, 19.10). Labelled `example` with the examples' tests of the same kind.
if(LIRF_BUILD_TESTS)
  add_test(NAME benchmark_sac_pendulum_refuses_an_unknown_option COMMAND sac_pendulum --bogus)
  set_tests_properties(benchmark_sac_pendulum_refuses_an_unknown_option PROPERTIES
    LABELS example PASS_REGULAR_EXPRESSION "^sac_pendulum: unknown option \\(--help lists them\\) \\(got --bogus\\)")
  add_test(NAME benchmark_sac_pendulum_fails_on_an_unknown_option COMMAND sac_pendulum --bogus)
  set_tests_properties(benchmark_sac_pendulum_fails_on_an_unknown_option PROPERTIES LABELS example WILL_FAIL TRUE)
  add_test(NAME benchmark_sac_pendulum_names_a_bad_integer COMMAND sac_pendulum --steps 1e23)
  set_tests_properties(benchmark_sac_pendulum_names_a_bad_integer PROPERTIES
    LABELS example PASS_REGULAR_EXPRESSION "^sac_pendulum: --steps needs an integer \\(got 1e23\\)")
  add_test(NAME benchmark_sac_pendulum_caps_the_budget COMMAND sac_pendulum --steps 100000000000)
  set_tests_properties(benchmark_sac_pendulum_caps_the_budget PROPERTIES
    LABELS example PASS_REGULAR_EXPRESSION "^sac_pendulum: --steps must be in \\[1, 100000000\\] \\(got 100000000000\\)"
    TIMEOUT 60)
  # The kernel benchmark at a tiny budget: every kernel runs and the line names its efficiency.
  add_test(NAME benchmark_kernels_reports_efficiency COMMAND kernels --seconds 0.001)
  set_tests_properties(benchmark_kernels_reports_efficiency PROPERTIES
    LABELS example PASS_REGULAR_EXPRESSION "kernels gflops=[0-9.]+ peak_fraction=[0-9.]+ fma_peak_gflops=[0-9.]+|built without SIMD")
  add_test(NAME benchmark_sac_update_names_the_option COMMAND sac_update --threads 0)
  set_tests_properties(benchmark_sac_update_names_the_option PROPERTIES
    LABELS example PASS_REGULAR_EXPRESSION "^sac_update: --threads must be in \\[1, 2\\] \\(got 0\\)")
endif()
