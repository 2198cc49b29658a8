# Each benchmark prints a last line `NAME key=value ...`.
function(lirf_benchmark name)
  cmake_parse_arguments(B "" "" "LIBS" ${ARGN})
  add_executable(${name} ${B_UNPARSED_ARGUMENTS})
  target_link_libraries(${name} PRIVATE lirf::lirf ${B_LIBS})
  lirf_own_target(${name})
endfunction()

lirf_benchmark(sac_pendulum sac_pendulum.cpp)
lirf_benchmark(sac_update sac_update.cpp)

if(TARGET lirf::envs)
  include(${CMAKE_CURRENT_SOURCE_DIR}/worlds.cmake)
endif()
