lirf_benchmark(env_step env_step.cpp LIBS lirf::envs)
if(LIRF_BUILD_TESTS)
  add_test(NAME benchmark_env_step_names_a_bad_scale COMMAND env_step --scale inf)
  set_tests_properties(benchmark_env_step_names_a_bad_scale PROPERTIES
    LABELS example PASS_REGULAR_EXPRESSION "^env_step: --scale must be finite \\(got inf\\)")
  add_test(NAME benchmark_env_step_fails_on_a_bad_scale COMMAND env_step --scale inf)
  set_tests_properties(benchmark_env_step_fails_on_a_bad_scale PROPERTIES LABELS example WILL_FAIL TRUE)
endif()
