# The worker of the distributed planner (docs/protocol.md, "Worker"): problem cache, evaluation
# threads and the DDS loop. `trajswarm worker` (services/cli/worker_command.cpp) runs it.
add_library(trajswarm_worker STATIC
  batch_triage.cpp
  cached_problem.cpp
  evaluation_pool.cpp
  worker.cpp)
# Included as "workers/worker.hpp".
target_include_directories(trajswarm_worker PUBLIC ${CMAKE_SOURCE_DIR})
# trajswarm_protocol: the costs go on the wire through its conversions.
target_link_libraries(trajswarm_worker PUBLIC trajswarm_core trajswarm_dds trajswarm_idl
  trajswarm_protocol spdlog::spdlog Threads::Threads)
