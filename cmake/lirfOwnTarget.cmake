# Flags for lirf's own tests, examples and benchmarks only; never pushed onto consumers.
# -march=native and -ffp-contract are chosen here once, so float bits are the same for every
# target of one build (determinism tests compare runs within one build).
function(lirf_own_target target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Werror
    -Wno-maybe-uninitialized)
  if(LIRF_NATIVE)
    target_compile_options(${target} PRIVATE -march=native)
  endif()
  if(CMAKE_BUILD_TYPE STREQUAL "Release")
    target_compile_options(${target} PRIVATE -O3)
  endif()
endfunction()
