function(lirf_example name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE lirf::lirf)
  lirf_own_target(${name})
endfunction()

# The commit the examples are built from, for the results they write (build_info.hpp). Only this
# one small file recompiles when the commit changes.
set(_build_info ${CMAKE_CURRENT_BINARY_DIR}/build_info.cpp)
add_custom_target(lirf_build_info_source
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DOUT=${_build_info}
          -P ${PROJECT_SOURCE_DIR}/cmake/lirfGitCommit.cmake
  BYPRODUCTS ${_build_info}
  COMMENT "Recording the commit the examples are built from")
add_library(lirf_build_info STATIC ${_build_info})
add_dependencies(lirf_build_info lirf_build_info_source)

lirf_example(pendulum_sac pendulum_sac.cpp)
lirf_example(custom_env custom_env.cpp)
# The template for a world of your own: an aliased toy world through the whole pipeline.
lirf_example(custom_interactive_world custom_interactive_world.cpp)
if(LIRF_BUILD_TESTS)
  # A smoke run at a tiny budget: the pipeline composes and runs on the template world end to
  # end; what it learns at this budget is not checked.
  add_test(NAME example_custom_interactive_world_smoke
    COMMAND custom_interactive_world --scale 0.02)
  set_tests_properties(example_custom_interactive_world_smoke PROPERTIES
    LABELS example
    PASS_REGULAR_EXPRESSION "custom_interactive_world vice=[0-9.]+ lirf=[0-9.]+ lirf_verify=[0-9.]+")

  # Bad command lines: one line on stderr that names the program and the option, and a non-zero
  # exit status (issue 19.6, 19.10).
  set(_bad ${CMAKE_CURRENT_BINARY_DIR}/bad_command_lines)
  add_test(NAME example_pendulum_sac_names_a_bad_integer COMMAND pendulum_sac --steps abc --csv ${_bad}/pendulum.csv)
  set_tests_properties(example_pendulum_sac_names_a_bad_integer PROPERTIES
    LABELS example PASS_REGULAR_EXPRESSION "^pendulum_sac: --steps needs an integer \\(got abc\\)")
  add_test(NAME example_pendulum_sac_names_an_unwritable_csv
    COMMAND pendulum_sac --steps 300 --csv /proc/nonexistent/x)
  set_tests_properties(example_pendulum_sac_names_an_unwritable_csv PROPERTIES
    LABELS example PASS_REGULAR_EXPRESSION "^pendulum_sac: CsvWriter\\(/proc/nonexistent/x\\): cannot create directory")
  add_test(NAME example_pendulum_sac_fails_on_an_unwritable_csv
    COMMAND pendulum_sac --steps 300 --csv /proc/nonexistent/x)
  set_tests_properties(example_pendulum_sac_fails_on_an_unwritable_csv PROPERTIES LABELS example WILL_FAIL TRUE)
  add_test(NAME example_custom_env_refuses_an_unknown_option COMMAND custom_env --bogus)
  set_tests_properties(example_custom_env_refuses_an_unknown_option PROPERTIES
    LABELS example PASS_REGULAR_EXPRESSION "^custom_env: unknown option \\(--help lists them\\) \\(got --bogus\\)")
  add_test(NAME example_custom_env_fails_on_an_unknown_option COMMAND custom_env --bogus)
  set_tests_properties(example_custom_env_fails_on_an_unknown_option PROPERTIES LABELS example WILL_FAIL TRUE)
  add_test(NAME example_custom_interactive_world_names_a_bad_scale COMMAND custom_interactive_world --scale 1e308)
  set_tests_properties(example_custom_interactive_world_names_a_bad_scale PROPERTIES
    LABELS example
    PASS_REGULAR_EXPRESSION "^custom_interactive_world: --scale must be in \\[1e-06, 100\\] \\(got 1e308\\)")
  add_test(NAME example_custom_interactive_world_fails_on_a_bad_scale COMMAND custom_interactive_world --scale 1e308)
  set_tests_properties(example_custom_interactive_world_fails_on_a_bad_scale PROPERTIES
    LABELS example WILL_FAIL TRUE)

  # custom_env runs, and the README's section "A world of your own" quotes it whole.
  add_test(NAME example_custom_env_smoke COMMAND custom_env --steps 600)
  set_tests_properties(example_custom_env_smoke PROPERTIES
    LABELS example PASS_REGULAR_EXPRESSION "^mean return -?[0-9.]+")
  add_test(NAME example_custom_env_is_the_readme_snippet
    COMMAND ${CMAKE_COMMAND} -DREADME=${PROJECT_SOURCE_DIR}/README.md
            -DSOURCE=${CMAKE_CURRENT_SOURCE_DIR}/custom_env.cpp
            "-DMARKER=the whole program is `examples/custom_env.cpp`"
            -P ${CMAKE_CURRENT_SOURCE_DIR}/readme_snippet.cmake)
  set_tests_properties(example_custom_env_is_the_readme_snippet PROPERTIES LABELS example)
endif()

if(TARGET lirf::envs)
  include(${CMAKE_CURRENT_SOURCE_DIR}/worlds.cmake)
endif()
