# The replay pages in a real browser (label `browser`): worlds_tour writes them, headless
# Chromium opens them (tests/browser/check_replay_pages.py, Python's standard library only).
# Without Chromium on PATH the test reports SKIPPED (exit status 77); without Python 3 it is not
# registered. .ci/run installs chromium, chromium-driver, python3 and libjs-three so that it runs in CI.
find_package(Python3 COMPONENTS Interpreter)
if(NOT Python3_Interpreter_FOUND)
  message(STATUS "Browser test: not registered (no python3)")
  return()
endif()
add_test(NAME browser_replay_pages
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_LIST_DIR}/check_replay_pages.py
          --worlds-tour $<TARGET_FILE:worlds_tour> --out ${CMAKE_CURRENT_BINARY_DIR}/browser_replay_pages)
set_tests_properties(browser_replay_pages PROPERTIES LABELS browser SKIP_RETURN_CODE 77 TIMEOUT 900)
