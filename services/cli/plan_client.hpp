#pragma once
// The client side of the distributed planner, shared by `plan` (without --in-process), `watch`,
// `cancel` and `coordinator`: the common DDS options, fresh ids, submitting a request and waiting
// for its end with a progress display, and turning the final status into the same PlanResult an
// in-process run returns.
#include <atomic>
#include <cstdint>
#include <optional>
#include <string>

#include <trajswarm_idl/trajswarm.h>
#include <CLI/CLI.hpp>

#include "protocol/plan_request.hpp"
#include "trajswarm/dds/participant.hpp"
#include "trajswarm/dds/settings.hpp"
#include "trajswarm/planning/planner.hpp"

namespace trajswarm::cli {

// --domain N and --profile FILE.xml of every DDS subcommand.
struct DdsOptions {
    int domain = 0;
    std::string profile;  // empty: trajswarm::dds::default_profile_path()
};

void add_dds_options(CLI::App& command, DdsOptions& options);
// Throws UsageError for a domain outside [0, kMaxDomainId].
dds::DdsSettings dds_settings(const DdsOptions& options);
// make_participant with the options; DDS failures become UsageError (bad profile, ...).
dds::ParticipantHandle make_cli_participant(const DdsOptions& options, const std::string& name);

// "<role>-<host>-<pid>-<16 random hex digits>": unique per process and call.
std::string fresh_id(const std::string& role);

// How long `plan` waits for a coordinator to answer, and for a worker to join a request that
// waits for workers, unless told otherwise (--coordinator-wait, --worker-wait; 0: for ever).
constexpr double kDefaultCoordinatorWaitSeconds = 30.0;
constexpr double kDefaultWorkerWaitSeconds = 60.0;

struct SubmitOptions {
    DdsOptions dds;
    double timeout_seconds = 0.0;  // give up (and cancel) after this long; 0: wait for ever
    // No status from any coordinator for this long: give up (the request is withdrawn); and
    // once one answered, no status from it (or a successor) for this long: give up too.
    double coordinator_wait_seconds = kDefaultCoordinatorWaitSeconds;
    // The request in WAITING_FOR_WORKERS for this long without a break: cancel it.
    double worker_wait_seconds = kDefaultWorkerWaitSeconds;
};

// Why the client ended a request that had not ended by itself.
enum class ClientStop {
    none,
    interrupted,     // SIGINT/SIGTERM
    timeout,         // --timeout
    no_coordinator,  // nobody answered within coordinator_wait_seconds
    // the coordinator that answered went silent for coordinator_wait_seconds (and none took
    // over): killed, stopped or cut off; its checkpoint keeps the request
    coordinator_silent,
    no_workers,  // waited for workers longer than worker_wait_seconds
};

struct SubmitOutcome {
    trajswarm_idl::PlanStatus status;           // the terminal status (state, reason, summary)
    ClientStop client_stop = ClientStop::none;  // set when this client cancelled or gave up
    bool cancel_unanswered = false;             // the cancel was sent but never confirmed
    // The last progress the followed coordinator published for the request.
    std::optional<trajswarm_idl::Progress> last_progress;
};

// Publishes `request` and follows it until a terminal status for this client: progress on stderr
// (a line rewritten in place on a terminal, a log line every few seconds otherwise), a log line
// every 5 s while no coordinator has answered or the request waits for workers. A status of
// this request id owned by another client means the id is taken: reported as REJECTED. On
// `interrupt`, timeout or a wait running out it sends a CancelRequest and waits up to 10 s for
// CANCELLED.
SubmitOutcome submit_and_wait(const coordinator::PlanRequestData& request,
                              const SubmitOptions& options, const std::atomic<bool>& interrupt);

// The PlanResult of a finished distributed run, as plan() would return it: decision, history,
// stop reason, counts and timings from the summary; the breakdown re-evaluated on the local
// model (the cost function is a pure function of the scenario and x). Throws Error if the status
// has no summary or its decision does not fit the model.
PlanResult plan_result_from_status(const CostModel& model,
                                   const coordinator::PlanRequestData& request,
                                   const trajswarm_idl::PlanStatus& status);

}  // namespace trajswarm::cli
