function(lirf_example name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE lirf::lirf)
  lirf_own_target(${name})
endfunction()

lirf_example(pendulum_sac pendulum_sac.cpp)
