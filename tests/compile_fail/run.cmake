# cmake -DCXX=<compiler> -DSRC=<source> -DCONCEPT=<regex> -DLIRF_INCLUDE=<dir> -DINCLUDES=<a|b>
#       -P run.cmake
# A compile-fail test: SRC must compile with LIRF_COMPILE_FAIL_FIXED defined (the positive
# control: the test can only pass for the mistake it is about) and must not compile without.
# Then the first error must be reported in SRC itself, and the first concept it explains itself
# by must be a lirf concept matching CONCEPT: that is what a user should read first, instead of
# an assertion deep inside Eigen. -fsyntax-only: the diagnostics come from the front end, and
# the test stays cheap in every build configuration.
foreach(v CXX SRC CONCEPT LIRF_INCLUDE INCLUDES)
  if(NOT DEFINED ${v})
    message(FATAL_ERROR "run.cmake: -D${v}=... is required")
  endif()
endforeach()
string(REPLACE "|" ";" _dirs "${INCLUDES}")
set(_cmd ${CMAKE_COMMAND} -E env LC_ALL=C ${CXX} -std=c++20 -fsyntax-only -fdiagnostics-color=never
         -Wall -Wextra -Wpedantic -Werror -I${LIRF_INCLUDE})
foreach(d IN LISTS _dirs)
  list(APPEND _cmd -isystem ${d})
endforeach()

execute_process(COMMAND ${_cmd} -DLIRF_COMPILE_FAIL_FIXED ${SRC}
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "positive control: ${SRC} with LIRF_COMPILE_FAIL_FIXED must compile (${rc})\n${out}${err}")
endif()

execute_process(COMMAND ${_cmd} ${SRC} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
set(log "${out}${err}")
if(rc EQUAL 0)
  message(FATAL_ERROR "${SRC} compiled, but it must not")
endif()

# The first error and the notes that explain it, up to the next error. Plain string matching:
# compiler output is full of brackets, which CMake's list splitting would not cut at.
string(REGEX MATCH "[^\n]*: error: [^\n]*" first "${log}")
if(first STREQUAL "")
  message(FATAL_ERROR "${SRC}: the compiler failed without an error line\n${log}")
endif()
string(FIND "${first}" "${SRC}:" at)
if(NOT at EQUAL 0)
  message(FATAL_ERROR "${SRC}: the first error is not in the source itself:\n${first}\n\nfull output:\n${log}")
endif()
string(FIND "${log}" "${first}" at)
string(LENGTH "${first}" n)
math(EXPR at "${at} + ${n}")
string(SUBSTRING "${log}" ${at} -1 block)
string(FIND "${block}" ": error: " next)
if(next GREATER -1)
  string(SUBSTRING "${block}" 0 ${next} block)
endif()
set(named "")
string(REGEX MATCH "[^\n]*required for the satisfaction of '([A-Za-z_:]+)<" sat "${block}")
if(sat)
  set(named "${CMAKE_MATCH_1}")
  string(FIND "${sat}" "${LIRF_INCLUDE}/lirf/" in_lirf)
  if(NOT in_lirf EQUAL 0)
    message(FATAL_ERROR "${SRC}: the first unsatisfied concept, ${named}, is not one of lirf's:\n${sat}")
  endif()
endif()
if(NOT named MATCHES "^(lirf::)?(${CONCEPT})$")
  if(named STREQUAL "")
    set(named "none")
  endif()
  message(FATAL_ERROR "${SRC}: the first error must be explained by lirf concept ${CONCEPT}, "
                      "it names ${named}:\n${first}\n\nfull output:\n${log}")
endif()
message(STATUS "${SRC}: fails as it should, first error at the use, explained by lirf::${named}")
