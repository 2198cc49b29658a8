# cmake -DSRC=<lirf source> -DBIN=<lirf build> -DWORK=<scratch dir> -P without_bullet.cmake
# envs is an optional component: install lirf, then on a consumer that cannot find Bullet
#   - find_package(lirf) (core only) configures, builds and runs the Pendulum consumer,
#   - OPTIONAL_COMPONENTS envs configures with lirf_envs_FOUND false,
#   - COMPONENTS envs fails and says that envs needs Bullet;
# and, as controls, the same two requests with Bullet visible find envs.
#
# Hiding Bullet: lirf looks for it with find_path/find_library (cmake/lirfBullet.cmake), which
# CMAKE_DISABLE_FIND_PACKAGE_Bullet does not reach (it stops only find_package(Bullet), passed
# too in case lirf ever uses that). Re-rooting every header and library search into an empty
# directory (CMAKE_FIND_ROOT_PATH + MODE_INCLUDE/LIBRARY ONLY) makes them fail wherever Bullet is
# installed, without touching the machine; packages (Eigen3's and lirf's own config files) are
# still searched as usual (MODE_PACKAGE BOTH), and the compiler's own header search is unaffected.
file(REMOVE_RECURSE ${WORK})
file(MAKE_DIRECTORY ${WORK}/empty-root)
execute_process(COMMAND ${CMAKE_COMMAND} --install ${BIN} --prefix ${WORK}/prefix
                RESULT_VARIABLE rc OUTPUT_QUIET)
if(rc)
  message(FATAL_ERROR "install failed: ${rc}")
endif()
set(hide_bullet -DCMAKE_DISABLE_FIND_PACKAGE_Bullet=ON -DCMAKE_FIND_ROOT_PATH=${WORK}/empty-root
    -DCMAKE_FIND_ROOT_PATH_MODE_INCLUDE=ONLY -DCMAKE_FIND_ROOT_PATH_MODE_LIBRARY=ONLY
    -DCMAKE_FIND_ROOT_PATH_MODE_PACKAGE=BOTH)

# configure(<name> <components> <expect: ok | fail> [extra args...]): output in `log`.
function(configure name components expect)
  execute_process(COMMAND ${CMAKE_COMMAND} -S ${SRC}/tests/package -B ${WORK}/${name} -DCMAKE_BUILD_TYPE=Release
                          -DLIRF_CONSUME=find_package -DLIRF_COMPONENTS=${components}
                          -DCMAKE_PREFIX_PATH=${WORK}/prefix ${ARGN}
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  set(log "${out}${err}" PARENT_SCOPE)
  if(expect STREQUAL "ok" AND rc)
    message(FATAL_ERROR "${name}: configure failed (${rc})\n${out}\n${err}")
  elseif(expect STREQUAL "fail" AND NOT rc)
    message(FATAL_ERROR "${name}: configure succeeded, but it must fail\n${out}\n${err}")
  endif()
  message(STATUS "${name}: configure ${expect} as expected")
endfunction()

function(expect_in name text)
  string(FIND "${log}" "${text}" at)
  if(at EQUAL -1)
    message(FATAL_ERROR "${name}: the output does not say '${text}'\n${log}")
  endif()
endfunction()

function(run name)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(rc)
    message(FATAL_ERROR "${name} failed (${rc})\n${out}\n${err}")
  endif()
  message(STATUS "${name} ok ${out}")
endfunction()

# The controls first: with Bullet visible, both requests find envs, so what follows fails
# because Bullet is hidden and for no other reason.
configure(control_optional optional ok)
expect_in(control_optional "lirf_envs_FOUND=TRUE")
configure(control_required required ok)

configure(core none ok ${hide_bullet})
run(core_build ${CMAKE_COMMAND} --build ${WORK}/core -j2)
run(core_run ${WORK}/core/consumer)

configure(optional optional ok ${hide_bullet})
expect_in(optional "lirf_envs_FOUND=FALSE")
expect_in(optional "optional component envs not found")

configure(required required fail ${hide_bullet})
expect_in(required "lirf: component envs needs Bullet 3, which was not found: no headers")
