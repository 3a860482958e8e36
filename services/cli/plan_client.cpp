#include "plan_client.hpp"

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <random>
#include <thread>

#include <spdlog/spdlog.h>

#include "cli_common.hpp"
#include "protocol/request_validation.hpp"
#include "protocol/wire.hpp"
#include "trajswarm/core/error.hpp"
#include "trajswarm/dds/dds_error.hpp"
#include "trajswarm/dds/reader.hpp"
#include "trajswarm/dds/writer.hpp"

namespace trajswarm::cli {
namespace {

using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;

double seconds_since(Clock::time_point start) {
    return std::chrono::duration<double>(Clock::now() - start).count();
}

// The progress line: rewritten in place on a terminal, a log line every 5 s otherwise.
class ProgressLine {
  public:
    ProgressLine() : terminal_(isatty(STDERR_FILENO) != 0) {}
    ~ProgressLine() { finish(); }

    void show(const trajswarm_idl::Progress& p) {
        const double now = seconds_since(start_);
        if (now - last_ < (terminal_ ? 0.1 : 5.0)) {
            return;
        }
        last_ = now;
        if (terminal_) {
            std::fprintf(stderr,
                         "\riteration %6llu  best %-12.6g  %8.0f eval/s  %3u workers  %8llu "
                         "evaluations ",
                         static_cast<unsigned long long>(p.iteration()), p.best_cost(),
                         p.evaluations_per_second(), p.active_workers(),
                         static_cast<unsigned long long>(p.evaluations()));
            std::fflush(stderr);
            open_ = true;
        } else {
            spdlog::info("iteration {}  best {:.6g}  {:.0f} eval/s  {} workers  {} evaluations",
                         p.iteration(), p.best_cost(), p.evaluations_per_second(),
                         p.active_workers(), p.evaluations());
        }
    }

    void finish() {
        if (open_) {
            std::fputc('\n', stderr);
            open_ = false;
        }
    }

  private:
    bool terminal_;
    bool open_ = false;
    Clock::time_point start_ = Clock::now();
    double last_ = -1e9;
};

}  // namespace

void add_dds_options(CLI::App& command, DdsOptions& options) {
    command.add_option("--domain", options.domain, "DDS domain id (0-232)")->capture_default_str();
    command.add_option("--profile", options.profile,
                       "Fast DDS XML profile (default: $TRAJSWARM_DDS_PROFILE or the shipped "
                       "loopback-only deploy/dds/loopback.xml)");
}

dds::DdsSettings dds_settings(const DdsOptions& options) {
    if (options.domain < 0 || options.domain > dds::kMaxDomainId) {
        throw UsageError("--domain: must be in [0, " + std::to_string(dds::kMaxDomainId) +
                         "], got " + std::to_string(options.domain));
    }
    dds::DdsSettings settings;
    settings.domain = options.domain;
    if (!options.profile.empty()) {
        settings.profile_path = options.profile;
    }
    return settings;
}

dds::ParticipantHandle make_cli_participant(const DdsOptions& options, const std::string& name) {
    const dds::DdsSettings settings = dds_settings(options);
    try {
        return dds::make_participant(settings, name);
    } catch (const dds::DdsError& e) {
        throw UsageError(e.what());
    }
}

std::string fresh_id(const std::string& role) {
    char host[64] = {};
    if (gethostname(host, sizeof host - 1) != 0) {
        std::snprintf(host, sizeof host, "host");
    }
    std::random_device device;
    const std::uint64_t random =
        (static_cast<std::uint64_t>(device()) << 32) ^ static_cast<std::uint64_t>(device());
    char text[160];
    std::snprintf(text, sizeof text, "%s-%s-%ld-%016llx", role.c_str(), host,
                  static_cast<long>(getpid()), static_cast<unsigned long long>(random));
    return text;
}

SubmitOutcome submit_and_wait(const coordinator::PlanRequestData& request,
                              const SubmitOptions& options, const std::atomic<bool>& interrupt) {
    auto participant = make_cli_participant(options.dds, "plan-client");
    dds::Reader<trajswarm_idl::PlanStatus> statuses(participant);
    dds::Reader<trajswarm_idl::Progress> progress(participant);
    dds::Writer<trajswarm_idl::PlanRequest> requests(participant);
    dds::Writer<trajswarm_idl::CancelRequest> cancels(participant);

    const trajswarm_idl::PlanRequest wire = coordinator::to_wire(request);
    requests.write(wire);  // TRANSIENT_LOCAL: reaches a coordinator that appears later too
    spdlog::info("plan: request '{}' submitted (domain {})", request.request_id,
                 options.dds.domain);

    SubmitOutcome outcome;
    outcome.status.request_id(request.request_id);
    ProgressLine line;
    const Clock::time_point start = Clock::now();
    Clock::time_point cancel_sent;
    bool cancelling = false;
    bool heard = false;
    double next_wait_note = 5.0;     // s: the next "still waiting" line
    double next_silence_note = 5.0;  // s: the next "the coordinator is silent" line
    bool waiting_for_workers = false;
    Clock::time_point waiting_for_workers_since;
    double next_worker_note = 5.0;
    trajswarm_idl::PlanState last_state = trajswarm_idl::RECEIVED;
    // The participant that answered first for our request: the coordinator. Statuses and
    // progress for our id from anyone else are ignored (a forged SUCCEEDED ended the client
    // with another's trajectory).
    // A coordinator refreshes an active request's status every 0.5 s: one silent for 3 s is
    // gone (killed, say), and the next that answers (its restarted successor) is taken.
    std::optional<dds::ParticipantId> coordinator_id;
    Clock::time_point coordinator_heard;
    std::uint64_t foreign_statuses = 0;
    // The newest status for our request from another participant: taken once the followed
    // coordinator has been silent for 3 s (its successor may have finished the request already).
    std::optional<dds::Received<trajswarm_idl::PlanStatus>> aside;
    // Before any coordinator is followed, a final SUCCEEDED/FAILED/CANCELLED as the first answer
    // is kept aside for 3 s too: a forged one can outrun the coordinator's first status (the
    // client's reader may match the coordinator's writer last). The coordinator tells a live
    // state first; a final one is taken alone only if nobody says more (a request that ended
    // before we matched).
    Clock::time_point aside_since;
    auto send_cancel = [&](const char* why) {
        trajswarm_idl::CancelRequest c;
        c.request_id(request.request_id);
        c.client_id(request.client_id);
        cancels.write(c);
        cancelling = true;
        cancel_sent = Clock::now();
        line.finish();
        spdlog::warn("plan: {}; cancelling request '{}'", why, request.request_id);
    };
    for (;;) {
        auto received = statuses.take_received(milliseconds(100));
        bool was_aside = false;
        if (!received && aside &&
            seconds_since(coordinator_id ? coordinator_heard : aside_since) > 3.0) {
            received = std::move(aside);
            aside.reset();
            was_aside = true;
        }
        if (received) {
            const trajswarm_idl::PlanStatus* status = &received->sample;
            if (status->request_id() == request.request_id && !coordinator_id && !was_aside &&
                coordinator::is_terminal(status->state()) &&
                status->state() != trajswarm_idl::REJECTED) {
                if (!aside)
                    aside_since = Clock::now();
                aside = *received;
                continue;
            }
            if (status->request_id() == request.request_id && coordinator_id &&
                *coordinator_id != received->sender && seconds_since(coordinator_heard) > 3.0) {
                spdlog::info("plan: the coordinator {} is silent; following {}",
                             dds::to_string(*coordinator_id), dds::to_string(received->sender));
                coordinator_id = received->sender;
            }
            if (status->request_id() == request.request_id && coordinator_id &&
                *coordinator_id != received->sender) {
                aside = *received;
                if (++foreign_statuses <= 3) {
                    spdlog::warn(
                        "plan: ignored a status for our request from {} (the coordinator "
                        "that answered is {})",
                        dds::to_string(received->sender), dds::to_string(*coordinator_id));
                }
            } else if (status->request_id() == request.request_id) {
                if (!coordinator_id) {
                    coordinator_id = received->sender;
                }
                coordinator_heard = Clock::now();
                heard = true;
                const bool foreign =
                    !status->client_id().empty() && status->client_id() != request.client_id;
                if (foreign && coordinator::is_duplicate_rejection(*status)) {
                    continue;  // another client's duplicate of our id was turned away
                }
                if (foreign) {
                    // The id belongs to another client's request: ours is the duplicate (its
                    // own rejection may have been overwritten before we matched).
                    outcome.status = *status;
                    outcome.status.state(trajswarm_idl::REJECTED);
                    outcome.status.reason("duplicate request id '" + request.request_id +
                                          "': in use by client '" + status->client_id() + "'");
                    outcome.status.has_summary(false);
                    break;
                }
                if (status->state() != last_state) {
                    last_state = status->state();
                    line.finish();
                    spdlog::info("plan: request '{}' {}{}{}", request.request_id,
                                 coordinator::state_name(last_state),
                                 status->reason().empty() ? "" : ": ", status->reason());
                }
                if (coordinator::is_terminal(status->state())) {
                    outcome.status = *status;
                    break;
                }
            }
        }
        for (const auto& p : progress.take_all_received()) {
            if (p.sample.request_id() == request.request_id && coordinator_id &&
                *coordinator_id == p.sender) {
                line.show(p.sample);
                outcome.last_progress = p.sample;
            }
        }
        const double waited = seconds_since(start);
        if (!heard && options.coordinator_wait_seconds <= 0 && waited > next_wait_note) {
            next_wait_note += 5.0;
            line.finish();
            spdlog::warn(
                "plan: no coordinator has answered on domain {} for {:.0f} s (waiting "
                "for ever: --coordinator-wait 0)",
                options.dds.domain, waited);
        } else if (!heard && waited > next_wait_note) {
            next_wait_note += 5.0;
            line.finish();
            spdlog::warn(
                "plan: no coordinator has answered on domain {} for {:.0f} s (giving up "
                "after {:g} s: --coordinator-wait)",
                options.dds.domain, waited, options.coordinator_wait_seconds);
        }
        // A coordinator refreshes an active request's status every 0.5 s: silence means it was
        // killed, stopped or cut off. A restarted one resumes the request from its checkpoint
        // and answers again; if none does within the coordinator wait, give up.
        if (heard && !cancelling) {
            const double silent = seconds_since(coordinator_heard);
            if (silent < 5.0) {
                next_silence_note = 5.0;
            } else if (silent > next_silence_note) {
                next_silence_note += 5.0;
                line.finish();
                spdlog::warn("plan: the coordinator has been silent for {:.0f} s{}", silent,
                             options.coordinator_wait_seconds > 0
                                 ? " (giving up after the --coordinator-wait)"
                                 : " (waiting for ever: --coordinator-wait 0)");
            }
            if (options.coordinator_wait_seconds > 0 && silent > options.coordinator_wait_seconds) {
                outcome.client_stop = ClientStop::coordinator_silent;
                outcome.status.request_id(request.request_id);
                outcome.status.state(trajswarm_idl::FAILED);
                outcome.status.reason("the coordinator has been silent for " +
                                      std::to_string(static_cast<int>(silent)) +
                                      " s (--coordinator-wait)");
                outcome.status.has_summary(false);
                break;
            }
        }
        if (last_state == trajswarm_idl::WAITING_FOR_WORKERS && !cancelling) {
            if (!waiting_for_workers) {
                waiting_for_workers = true;
                waiting_for_workers_since = Clock::now();
                next_worker_note = 5.0;
            }
            const double without = seconds_since(waiting_for_workers_since);
            if (without > next_worker_note) {
                next_worker_note += 5.0;
                line.finish();
                if (options.worker_wait_seconds > 0) {
                    spdlog::warn(
                        "plan: request '{}' has waited {:.0f} s for a worker (giving up "
                        "after {:g} s: --worker-wait)",
                        request.request_id, without, options.worker_wait_seconds);
                } else {
                    spdlog::warn(
                        "plan: request '{}' has waited {:.0f} s for a worker (waiting "
                        "for ever: --worker-wait 0)",
                        request.request_id, without);
                }
            }
            if (options.worker_wait_seconds > 0 && without > options.worker_wait_seconds) {
                outcome.client_stop = ClientStop::no_workers;
                send_cancel("no worker joined within --worker-wait");
            }
        } else {
            waiting_for_workers = false;
        }
        const bool interrupted = interrupt.load();
        const bool timed_out = options.timeout_seconds > 0 && waited > options.timeout_seconds;
        const bool no_coordinator = !heard && options.coordinator_wait_seconds > 0 &&
                                    waited > options.coordinator_wait_seconds;
        if (!heard && (interrupted || timed_out || no_coordinator)) {
            // Nobody to cancel: the request is withdrawn (disposed) below.
            outcome.client_stop = interrupted ? ClientStop::interrupted
                                  : timed_out ? ClientStop::timeout
                                              : ClientStop::no_coordinator;
            outcome.status.request_id(request.request_id);
            outcome.status.state(trajswarm_idl::FAILED);
            outcome.status.reason(
                interrupted
                    ? "interrupted before any coordinator answered"
                    : "no coordinator answered on domain " + std::to_string(options.dds.domain) +
                          " within " + (timed_out ? "the --timeout" : "the --coordinator-wait") +
                          " (is a coordinator running on this domain?)");
            break;
        }
        if (!cancelling && interrupted) {
            outcome.client_stop = ClientStop::interrupted;
            send_cancel("interrupted");
        }
        if (!cancelling && timed_out) {
            outcome.client_stop = ClientStop::timeout;
            send_cancel("timeout");
        }
        if (cancelling && seconds_since(cancel_sent) > 10.0) {
            outcome.cancel_unanswered = true;
            outcome.status.request_id(request.request_id);
            outcome.status.state(trajswarm_idl::FAILED);
            outcome.status.reason("no answer from the coordinator to the cancel");
            break;
        }
    }
    line.finish();
    // Instance hygiene: the request (and a cancel) are done with.
    try {
        requests.dispose(wire);
        if (cancelling) {
            trajswarm_idl::CancelRequest c;
            c.request_id(request.request_id);
            cancels.dispose(c);
        }
        requests.wait_for_acknowledgments(milliseconds(1000));
    } catch (const std::exception& e) {
        spdlog::debug("plan: request not disposed: {}", e.what());
    }
    return outcome;
}

PlanResult plan_result_from_status(const CostModel& model,
                                   const coordinator::PlanRequestData& request,
                                   const trajswarm_idl::PlanStatus& status) {
    if (!status.has_summary()) {
        throw Error("the coordinator's final status carries no result summary");
    }
    const trajswarm_idl::PlanSummary& s = status.summary();
    PlanResult result;
    result.run = coordinator::run_request(request);
    if (s.parameter_names().size() != s.parameter_values().size()) {
        throw Error("result summary: parameter names and values differ in length");
    }
    for (std::size_t i = 0; i < s.parameter_names().size(); ++i) {
        result.parameters.emplace_back(s.parameter_names()[i], s.parameter_values()[i]);
    }
    result.threads = s.worker_threads();
    result.x = s.decision();
    result.stop_reason = coordinator::stop_reason_from_string(s.stop_reason());
    result.iterations = status.iteration();
    result.evaluations = status.evaluations();
    result.evaluations_to_first_feasible = s.evaluations_to_first_feasible();
    result.wall_seconds = s.wall_seconds();
    result.evaluation_seconds = s.evaluation_seconds();
    result.history = coordinator::history_of(s);
    result.best_cost = s.best_cost();
    if (!result.x.empty()) {
        if (static_cast<int>(result.x.size()) != model.dimension()) {
            throw Error("result summary: decision of " + std::to_string(result.x.size()) +
                        " values for a model of dimension " + std::to_string(model.dimension()));
        }
        CostWorkspace workspace(model);
        result.cost = evaluate_checked(model, result.x, workspace);
    }
    return result;
}

}  // namespace trajswarm::cli
