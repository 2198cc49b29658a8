lirf_example(worlds_tour worlds_tour.cpp)
target_link_libraries(worlds_tour PRIVATE lirf::envs)

# The main job: LIRF on the door.
lirf_example(door_locking door_locking.cpp)
target_link_libraries(door_locking PRIVATE lirf::envs)

# The Manual IRF baseline on the time-aware door, from door_locking's D.
lirf_example(door_manual_irf door_manual_irf.cpp)
target_link_libraries(door_manual_irf PRIVATE lirf::envs)

# Smoke runs of the two door programs on tiny budgets (Release CI only: examples are not built
# under the sanitizers). They check that the programs run end to end and that door_manual_irf
# reads the checkpoint door_locking writes, not what either learns.
if(LIRF_BUILD_TESTS)
  set(_smoke ${CMAKE_CURRENT_BINARY_DIR}/smoke_door_locking)
  add_test(NAME example_door_locking_smoke
    COMMAND door_locking --fresh --scale 0.01 --out ${_smoke})
  set_tests_properties(example_door_locking_smoke PROPERTIES
    LABELS example FIXTURES_SETUP door_checkpoint PASS_REGULAR_EXPRESSION "door_locking vice=[0-9.]+ lirf=")
  # Four frames are the other instantiation (its own networks' shapes); a third is refused.
  add_test(NAME example_door_locking_four_frames_smoke
    COMMAND door_locking --fresh --scale 0.005 --frames 4 --out ${CMAKE_CURRENT_BINARY_DIR}/smoke_door_locking_4)
  set_tests_properties(example_door_locking_four_frames_smoke PROPERTIES
    LABELS example PASS_REGULAR_EXPRESSION "door_locking vice=[0-9.]+ lirf=")
  add_test(NAME example_door_locking_rejects_three_frames
    COMMAND door_locking --frames 3 --out ${CMAKE_CURRENT_BINARY_DIR}/smoke_door_locking_3)
  set_tests_properties(example_door_locking_rejects_three_frames PROPERTIES
    LABELS example WILL_FAIL TRUE)
  add_test(NAME example_door_locking_names_the_bad_frames
    COMMAND door_locking --frames 3 --out ${CMAKE_CURRENT_BINARY_DIR}/smoke_door_locking_3)
  set_tests_properties(example_door_locking_names_the_bad_frames PROPERTIES
    LABELS example PASS_REGULAR_EXPRESSION "^door_locking: --frames must be 2 or 4 \\(got 3\\)")
  add_test(NAME example_door_manual_irf_smoke
    COMMAND door_manual_irf --checkpoint ${_smoke}/door_locking.ckpt --steps 300)
  set_tests_properties(example_door_manual_irf_smoke PROPERTIES
    LABELS example FIXTURES_REQUIRED door_checkpoint PASS_REGULAR_EXPRESSION "door_manual_irf lirf=[0-9.]+ ")
endif()
