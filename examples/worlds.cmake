lirf_example(worlds_tour worlds_tour.cpp)
target_link_libraries(worlds_tour PRIVATE lirf::envs)
