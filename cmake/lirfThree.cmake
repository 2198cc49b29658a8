# three.js for the replay pages (lirf/viz/replay_html.hpp): Debian's libjs-three. The pages
# inline the file at run time from the path found here, so that each page is self-contained;
# without it they draw with their own canvas renderer. Only lirf's own build gets the path
# (BUILD_INTERFACE): an installed lirf's users pass ReplayPageOptions::three_js themselves.
find_file(LIRF_THREE_JS three.min.js PATHS /usr/share/javascript/three NO_DEFAULT_PATH
          DOC "three.js inlined into the replay pages (Debian: libjs-three)")
if(LIRF_THREE_JS)
  target_compile_definitions(lirf INTERFACE $<BUILD_INTERFACE:LIRF_THREE_JS="${LIRF_THREE_JS}">)
  message(STATUS "Replay pages: three.js from ${LIRF_THREE_JS}")
else()
  message(STATUS "Replay pages: no three.js (apt-get install libjs-three); they draw with a canvas renderer")
endif()
