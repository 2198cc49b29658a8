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
endif()

if(TARGET lirf::envs)
  include(${CMAKE_CURRENT_SOURCE_DIR}/worlds.cmake)
endif()
