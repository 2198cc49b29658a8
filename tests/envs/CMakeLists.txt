# Tests of the bundled Bullet worlds: every test_*.cpp here is one doctest executable.
file(GLOB _lirf_env_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(_src IN LISTS _lirf_env_tests)
  get_filename_component(_name ${_src} NAME_WE)
  lirf_test(envs_${_name} ${_src} LIBS lirf::envs)
endforeach()
