lirf_example(worlds_tour worlds_tour.cpp)
target_link_libraries(worlds_tour PRIVATE lirf::envs)

# The main job: LIRF on the door.
lirf_example(door_locking door_locking.cpp)
target_link_libraries(door_locking PRIVATE lirf::envs)

# The Manual IRF baseline on the time-aware door, from door_locking's D.
lirf_example(door_manual_irf door_manual_irf.cpp)
target_link_libraries(door_manual_irf PRIVATE lirf::envs)
