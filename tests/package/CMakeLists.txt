# A tiny downstream project: proves that an installed lirf (find_package), a source tree
# (add_subdirectory) and FetchContent all give working lirf::lirf and lirf::envs targets.
cmake_minimum_required(VERSION 3.20)
project(lirf_consumer LANGUAGES CXX)
set(LIRF_CONSUME "find_package" CACHE STRING "find_package | subdirectory | fetchcontent")
set(LIRF_SOURCE_DIR "" CACHE PATH "lirf's source tree (subdirectory, fetchcontent)")

if(LIRF_CONSUME STREQUAL "find_package")
  find_package(lirf 0.1 CONFIG REQUIRED COMPONENTS envs)
elseif(LIRF_CONSUME STREQUAL "subdirectory")
  add_subdirectory(${LIRF_SOURCE_DIR} lirf)
else()
  include(FetchContent)
  FetchContent_Declare(lirf SOURCE_DIR ${LIRF_SOURCE_DIR})
  FetchContent_MakeAvailable(lirf)
endif()
if(TARGET lirf_test OR TARGET test_sac)
  message(FATAL_ERROR "lirf's own tests must not be built when lirf is a subproject")
endif()

add_executable(consumer consumer.cpp)
target_link_libraries(consumer PRIVATE lirf::lirf)
add_executable(consumer_envs consumer_envs.cpp)
target_link_libraries(consumer_envs PRIVATE lirf::envs)
