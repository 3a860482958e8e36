#pragma once
// A Problem as a worker keeps it: the cost model built from the Problem's sources and one
// workspace per evaluation thread. Built once per (request_id, revision) and shared by every batch
// of that revision; in-flight batches keep it alive after the Problem is gone.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <array>
#include <cstdint>

#include <trajswarm_idl/trajswarm.h>

#include "trajswarm/problem/trajectory_cost.hpp"

namespace trajswarm::worker {

struct CachedProblem {
    std::string request_id;
    std::uint64_t revision = 0;
    std::unique_ptr<CostModel> model;  // null when the build failed
    std::string error;                 // why the build failed; empty on success
    // workspaces[k] belongs to evaluation thread k alone.
    std::vector<std::unique_ptr<CostWorkspace>> workspaces;
    double build_seconds = 0;
    // The participant that published it: later revisions are taken only from it (a Problem
    // with a higher revision from anyone else made the worker drop every real batch as stale).
    std::array<std::uint8_t, 12> publisher{};

    bool ok() const { return model != nullptr; }
};

// Builds the scenario (label "request <id>") and its cost model plus `threads` workspaces. Never
// throws for bad content: an invalid scenario or URDF, or a Problem.dimension that differs from
// the scenario's decision vector length, is reported in `error` with a null model.
std::shared_ptr<CachedProblem> build_cached_problem(const trajswarm_idl::Problem& problem,
                                                    std::size_t threads);

}  // namespace trajswarm::worker
