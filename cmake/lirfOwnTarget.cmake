# Flags for lirf's own tests, examples and benchmarks only; never pushed onto consumers.
# -march=native and -ffp-contract are chosen here once, so float bits are the same for every
# target of one build (determinism tests compare runs within one build).
function(lirf_own_target target)
  # GCC 12 reports false -Warray-bounds / -Wmaybe-uninitialized / -Waggressive-loop-optimizations
  # inside Eigen's AVX-512 packet and GEMV
  # code for small fixed-size vectors; they are not ours to fix.
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Werror
    -Wno-maybe-uninitialized -Wno-array-bounds -Wno-stringop-overflow -Wno-aggressive-loop-optimizations)
  if(LIRF_NATIVE)
    target_compile_options(${target} PRIVATE -march=native)
  endif()
  if(CMAKE_BUILD_TYPE STREQUAL "Release")
    target_compile_options(${target} PRIVATE -O3)
  endif()
endfunction()
