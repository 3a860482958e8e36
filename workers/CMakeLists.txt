# The worker of the distributed planner (docs/protocol.md, "Worker"): problem cache, evaluation
# threads and the DDS loop. `trajswarm worker` (services/cli/worker_command.cpp) runs it.
add_library(trajswarm_worker STATIC
  batch_triage.cpp
  cached_problem.cpp
  evaluation_pool.cpp
  worker.cpp)
# Included as "workers/worker.hpp".
target_include_directories(trajswarm_worker PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(trajswarm_worker PUBLIC trajswarm_core trajswarm_dds trajswarm_idl
  spdlog::spdlog Threads::Threads)
