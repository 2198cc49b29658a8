cmake_minimum_required(VERSION 3.20)
project(lirf VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Header-only C++20 library for interactive reward learning (LIRF, CoRL 2022)")

# Checkpoints record the version include/lirf/core/version.hpp states: it must be this one.
file(STRINGS "${CMAKE_CURRENT_SOURCE_DIR}/include/lirf/core/version.hpp" _lirf_version_line
     REGEX "string_view version = ")
string(REGEX MATCH "\"([^\"]*)\"" _lirf_version_match "${_lirf_version_line}")
if(NOT CMAKE_MATCH_1 STREQUAL PROJECT_VERSION)
  message(FATAL_ERROR "include/lirf/core/version.hpp says '${CMAKE_MATCH_1}', project(VERSION) ${PROJECT_VERSION}")
endif()

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(GNUInstallDirs)  # before any target uses CMAKE_INSTALL_INCLUDEDIR

# Tests, examples and benchmarks are ours: build them only when lirf is the top-level project.
set(_lirf_top OFF)
if(CMAKE_SOURCE_DIR STREQUAL CMAKE_CURRENT_SOURCE_DIR)
  set(_lirf_top ON)
  if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
    set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
  endif()
endif()
option(LIRF_BUILD_TESTS "Build lirf's tests" ${_lirf_top})
option(LIRF_BUILD_EXAMPLES "Build lirf's examples" ${_lirf_top})
option(LIRF_BUILD_BENCHMARKS "Build lirf's benchmarks" ${_lirf_top})
option(LIRF_WITH_BULLET "Provide lirf::envs (the bundled Bullet worlds)" ON)
option(LIRF_BULLET_DOUBLE "Use Debian's double-precision Bullet build (*-float64)" OFF)
option(LIRF_NATIVE "Compile lirf's own targets with -march=native" ON)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)

# ---- lirf::lirf: the core, header-only, no Bullet -------------------------------------------
add_library(lirf INTERFACE)
add_library(lirf::lirf ALIAS lirf)
target_compile_features(lirf INTERFACE cxx_std_20)
target_link_libraries(lirf INTERFACE Eigen3::Eigen)
target_include_directories(lirf INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
include(lirfThree)  # three.js for the replay pages, if installed

# ---- lirf::envs: the bundled Bullet worlds --------------------------------------------------
if(LIRF_WITH_BULLET)
  include(lirfBullet)
  lirf_find_bullet(${LIRF_BULLET_DOUBLE})
  add_library(lirf_envs INTERFACE)
  set_target_properties(lirf_envs PROPERTIES EXPORT_NAME envs)
  add_library(lirf::envs ALIAS lirf_envs)
  target_link_libraries(lirf_envs INTERFACE lirf lirf::bullet)
endif()

# ---- install + package ----------------------------------------------------------------------
include(CMakePackageConfigHelpers)
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
# Two export sets: lirfConfig.cmake loads lirf::envs (and looks for Bullet) only when a consumer
# asks for the envs component, so lirf::lirf alone never depends on Bullet being findable.
install(TARGETS lirf EXPORT lirfTargets)
install(EXPORT lirfTargets NAMESPACE lirf:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/lirf)
if(LIRF_WITH_BULLET)
  install(TARGETS lirf_envs EXPORT lirfEnvsTargets)
  install(EXPORT lirfEnvsTargets NAMESPACE lirf:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/lirf)
endif()
configure_package_config_file(cmake/lirfConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/lirfConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/lirf)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/lirfConfigVersion.cmake
  COMPATIBILITY SameMinorVersion ARCH_INDEPENDENT)
install(FILES
  ${CMAKE_CURRENT_BINARY_DIR}/lirfConfig.cmake
  ${CMAKE_CURRENT_BINARY_DIR}/lirfConfigVersion.cmake
  cmake/lirfBullet.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/lirf)

# ---- our own targets ------------------------------------------------------------------------
if(LIRF_BUILD_TESTS OR LIRF_BUILD_EXAMPLES OR LIRF_BUILD_BENCHMARKS)
  include(lirfOwnTarget)
endif()
if(LIRF_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(LIRF_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()
if(LIRF_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
