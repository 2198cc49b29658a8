function(lirf_example name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE lirf::lirf)
  lirf_own_target(${name})
endfunction()

lirf_example(pendulum_sac pendulum_sac.cpp)
lirf_example(custom_env custom_env.cpp)

if(TARGET lirf::envs)
  include(${CMAKE_CURRENT_SOURCE_DIR}/worlds.cmake)
endif()
