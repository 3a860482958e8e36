#pragma once
// The client side of the distributed planner, shared by `plan` (without --in-process), `watch`,
// `cancel` and `coordinator`: the common DDS options, fresh ids, submitting a request and waiting
// for its end with a progress display, and turning the final status into the same PlanResult an
// in-process run returns.
#include <atomic>
#include <cstdint>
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

struct SubmitOptions {
    DdsOptions dds;
    double timeout_seconds = 0.0;  // give up (and cancel) after this long; 0: wait for ever
};

struct SubmitOutcome {
    trajswarm_idl::PlanStatus status;  // the terminal status (state, reason, summary)
    bool timed_out = false;
    bool interrupted = false;  // SIGINT/SIGTERM: a cancel was sent
};

// Publishes `request` and follows it until a terminal status for this client: progress on stderr
// (a line rewritten in place on a terminal, a log line every few seconds otherwise). A status of
// this request id owned by another client means the id is taken: reported as REJECTED. On
// `interrupt` or timeout it sends a CancelRequest and waits up to 10 s for CANCELLED.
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
