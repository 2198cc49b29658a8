lirf_benchmark(env_step env_step.cpp LIBS lirf::envs)
