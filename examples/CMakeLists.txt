function(lirf_example name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE lirf::lirf)
  lirf_own_target(${name})
endfunction()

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
