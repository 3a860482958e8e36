// Example 01: submit one plan request to a trajswarm coordinator and watch it to the end.
//
// A template for your own client. It uses only two things, on purpose:
//   - the wire types generated from idl/trajswarm.idl (CMake target trajswarm_idl), and
//   - the plain Fast DDS 2.9 API (eprosima::fastdds::dds::*).
// Nothing from trajswarm's own libraries: everything a client must know is spelled out here
// (topic names, QoS, the transport rule, the request lifecycle). See docs/client_example.md.
//
//   trajswarm_example_submit_and_watch --scenario S.yaml --urdf ROBOT.urdf [--limits L.yaml]
//       [--algorithm ga|pso|sa] [--seed N] [--max-evaluations N] [--request-id ID]
//       [--client-id ID] [--timeout S] [--domain N] [--profile FILE.xml]
//
// Exit codes: 0 SUCCEEDED; 1 FAILED, CANCELLED or timed out; 2 bad input, unusable DDS profile
// or request REJECTED by the coordinator.
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <trajswarm_idl/trajswarm.h>
#include <trajswarm_idl/trajswarmPubSubTypes.h>
#include <fastdds/dds/core/condition/WaitSet.hpp>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#ifndef TRAJSWARM_EXAMPLE_DEFAULT_PROFILE
#error "TRAJSWARM_EXAMPLE_DEFAULT_PROFILE must be defined by the build (path of loopback.xml)"
#endif

#include "01_command_line.hpp"

namespace {

using namespace example01;
namespace dds = eprosima::fastdds::dds;
using ReturnCode = eprosima::fastrtps::types::ReturnCode_t;
using Clock = std::chrono::steady_clock;

// --- 2. QoS: must be what the coordinator uses (common/dds/src/qos.cpp) -----------------------
//
// Reliability and durability decide whether a reader and a writer match at all: a RELIABLE
// reader does not match a BEST_EFFORT writer, a TRANSIENT_LOCAL reader does not match a VOLATILE
// writer. History and resource limits do not affect matching but what you receive: KEEP_LAST 1
// per request instance, up to 1024 instances, as on the coordinator's side.

constexpr std::int32_t kMaxInstances = 1024;  // requests a keyed topic may hold at once

template <typename Qos>
void shape_qos(Qos& qos, dds::DurabilityQosPolicyKind durability) {
    qos.reliability().kind = dds::RELIABLE_RELIABILITY_QOS;  // every trajswarm topic is reliable
    qos.durability().kind = durability;
    qos.history().kind = dds::KEEP_LAST_HISTORY_QOS;
    qos.history().depth = 1;  // only the newest value per request matters
    qos.resource_limits().max_instances = kMaxInstances;
    qos.resource_limits().max_samples_per_instance = 1;
    // Fast DDS refuses the endpoint (create_* returns nullptr) unless
    // max_samples >= max_instances * max_samples_per_instance.
    qos.resource_limits().max_samples = kMaxInstances;
    qos.resource_limits().allocated_samples = 16;  // grow with use, not up front
}

// PlanRequest and CancelRequest ("request" class). TRANSIENT_LOCAL: the writer keeps the
// request, so a coordinator discovered later (or restarting) still receives it.
dds::DataWriterQos request_writer_qos() {
    dds::DataWriterQos qos;
    shape_qos(qos, dds::TRANSIENT_LOCAL_DURABILITY_QOS);
    qos.reliability().max_blocking_time = eprosima::fastrtps::Duration_t(1, 0);
    // Heartbeats every 50 ms instead of Fast DDS's 3 s: acknowledgements (and our final
    // wait_for_acknowledgments) complete quickly.
    qos.reliable_writer_qos().times.heartbeatPeriod = eprosima::fastrtps::Duration_t(0, 50000000);
    return qos;
}

// PlanStatus and BestTrajectory ("latest state" class). TRANSIENT_LOCAL: a client that joins
// late still gets the current status and best of every live request.
dds::DataReaderQos latest_state_reader_qos() {
    dds::DataReaderQos qos;
    shape_qos(qos, dds::TRANSIENT_LOCAL_DURABILITY_QOS);
    return qos;
}

// Progress ("periodic" class). VOLATILE, as the coordinator's writer: a TRANSIENT_LOCAL reader
// would not match it. Reports sent before we matched are simply not seen.
dds::DataReaderQos periodic_reader_qos() {
    dds::DataReaderQos qos;
    shape_qos(qos, dds::VOLATILE_DURABILITY_QOS);
    return qos;
}

// --- 3. Participant: only from the explicitly loaded, checked profile --------------------------

// Fast DDS's built-in defaults announce by multicast on every network interface. So: load the
// profile file first (profiles load lazily; asking for any QoS before this returns the built-in
// defaults), take the participant QoS from it, refuse it unless it lists its own transports.
dds::DomainParticipantQos load_participant_qos(const std::string& profile_path) {
    // The participant profile name in deploy/dds/loopback.xml.
    const char* const profile_name = "trajswarm_participant";
    if (!std::ifstream(profile_path)) {
        throw UsageError("--profile: cannot open '" + profile_path + "'");
    }
    auto* factory = dds::DomainParticipantFactory::get_instance();
    if (factory->load_XML_profiles_file(profile_path) != ReturnCode::RETCODE_OK) {
        throw UsageError("--profile: '" + profile_path + "' is not a valid Fast DDS XML profile");
    }
    dds::DomainParticipantQos qos;
    if (factory->get_participant_qos_from_profile(profile_name, qos) != ReturnCode::RETCODE_OK) {
        throw UsageError("--profile: '" + profile_path + "' has no participant profile '" +
                         profile_name + "'");
    }
    if (qos.transport().use_builtin_transports || qos.transport().user_transports.empty()) {
        throw UsageError("--profile: '" + profile_path +
                         "' enables Fast DDS's builtin transports (useBuiltinTransports is not "
                         "false, or no userTransports): they multicast on every interface. "
                         "Refusing to start; use deploy/dds/loopback.xml");
    }
    // With this variable set, Fast DDS silently turns the participant into a Discovery Server
    // client of the servers it names, whatever the profile says.
    if (const char* servers = std::getenv("ROS_DISCOVERY_SERVER"); servers && *servers) {
        throw UsageError("ROS_DISCOVERY_SERVER is set ('" + std::string(servers) +
                         "'): Fast DDS would send discovery there. Unset it");
    }
    return qos;
}

// Every entity below is created from the participant; delete_contained_entities() removes them.
struct Participant {
    dds::DomainParticipant* p = nullptr;
    ~Participant() {
        if (p != nullptr) {
            p->delete_contained_entities();
            dds::DomainParticipantFactory::get_instance()->delete_participant(p);
        }
    }
};

// Registers the generated type and creates its topic. The topic name and the registered type
// name ("trajswarm_idl::PlanRequest", from the PubSubType) must both match the coordinator's.
template <typename PubSubType>
dds::Topic* make_topic(dds::DomainParticipant* participant, const char* topic_name) {
    dds::TypeSupport type(new PubSubType());
    if (type.register_type(participant) != ReturnCode::RETCODE_OK) {
        throw std::runtime_error(std::string("register_type failed for ") + topic_name);
    }
    dds::Topic* topic =
        participant->create_topic(topic_name, type.get_type_name(), dds::TOPIC_QOS_DEFAULT);
    if (topic == nullptr)
        throw std::runtime_error(std::string("create_topic failed: ") + topic_name);
    return topic;
}

template <typename T>
T* not_null(T* entity, const char* what) {
    if (entity == nullptr)
        throw std::runtime_error(std::string(what) + " failed");
    return entity;
}

bool matched(dds::DataReader* reader) {
    dds::SubscriptionMatchedStatus status;
    return reader->get_subscription_matched_status(status) == ReturnCode::RETCODE_OK &&
           status.current_count > 0;
}

// Who speaks for our request: the participant (GUID prefix) that sent its first status, the
// coordinator. Without DDS Security anyone on the domain can write samples with our request id
// (a forged SUCCEEDED, say); only the coordinator's are believed.
struct Coordinator {
    bool known = false;
    eprosima::fastrtps::rtps::GuidPrefix_t prefix;
    std::size_t ignored = 0;  // samples about our request from anyone else
};

// Takes every received sample of our request from the coordinator (the first sender of a status
// binds it when `binds`). Other requests' samples (the topics are shared by every client), other
// senders' and invalid samples (notices of disposed instances) are dropped.
template <typename T>
std::vector<T> take_ours(dds::DataReader* reader, const std::string& request_id,
                         Coordinator& coordinator, bool binds) {
    std::vector<T> ours;
    T sample;
    dds::SampleInfo info;
    while (reader->take_next_sample(&sample, &info) == ReturnCode::RETCODE_OK) {
        if (!info.valid_data || sample.request_id() != request_id)
            continue;
        const auto& sender = info.sample_identity.writer_guid().guidPrefix;
        if (!coordinator.known && binds) {
            coordinator.known = true;
            coordinator.prefix = sender;
        }
        if (coordinator.known && sender == coordinator.prefix)
            ours.push_back(sample);
        else if (coordinator.known && coordinator.ignored++ == 0)
            std::fprintf(stderr,
                         "ignored a sample about our request from another participant "
                         "than the coordinator\n");
    }
    return ours;
}

const char* state_name(trajswarm_idl::PlanState state) {
    // In the IDL's order.
    static const char* const names[] = {"RECEIVED", "ACCEPTED",  "REJECTED", "WAITING_FOR_WORKERS",
                                        "RUNNING",  "SUCCEEDED", "FAILED",   "CANCELLED"};
    return state <= trajswarm_idl::CANCELLED ? names[state] : "UNKNOWN";
}

bool is_terminal(trajswarm_idl::PlanState s) {
    return s == trajswarm_idl::REJECTED || s == trajswarm_idl::SUCCEEDED ||
           s == trajswarm_idl::FAILED || s == trajswarm_idl::CANCELLED;
}

void print_progress(const trajswarm_idl::Progress& progress) {
    std::printf("progress: iteration %llu, %llu evaluations, best %.6g, %.0f eval/s, %u workers\n",
                static_cast<unsigned long long>(progress.iteration()),
                static_cast<unsigned long long>(progress.evaluations()), progress.best_cost(),
                progress.evaluations_per_second(), progress.active_workers());
}

// The best so far. Its timed samples are parallel sequences: times (n), joints (n x 6),
// positions (n x 3), quaternions (n x 4), row-major; the NURBS curve comes with it (see the IDL).
void print_best(const trajswarm_idl::BestTrajectory& best) {
    const double duration = best.times().empty() ? 0.0 : best.times().back();
    std::printf("best: iteration %llu, %llu evaluations, cost %.17g, %s, %zu samples over %.3f s\n",
                static_cast<unsigned long long>(best.iteration()),
                static_cast<unsigned long long>(best.evaluations()), best.cost(),
                best.breakdown().feasible() ? "feasible" : "NOT feasible", best.times().size(),
                duration);
}

double seconds_since(Clock::time_point start) {
    return std::chrono::duration<double>(Clock::now() - start).count();
}

std::atomic<bool> g_interrupted{false};  // set by SIGINT/SIGTERM: cancel the request

// --- 4. The request: scenario and robot travel as file *contents* -----------------------------

trajswarm_idl::PlanRequest make_request(const Options& o) {
    trajswarm_idl::PlanRequest request;
    request.request_id(o.request_id);  // the key: statuses, progress and bests carry it back
    request.client_id(o.client_id);    // tells our statuses from a duplicate id's
    request.scenario_yaml(read_file(o.scenario_file, "--scenario"));
    request.robot_urdf(read_file(o.urdf_file, "--urdf"));
    if (!o.limits_file.empty()) {
        request.acceleration_limits(read_acceleration_limits(o.limits_file));
        request.torque_limits(read_torque_limits(o.limits_file));
    } else {
        std::printf("note: no --limits; the coordinator uses placeholder acceleration limits\n");
    }
    request.algorithm(o.algorithm);  // validated by the coordinator (REJECTED if unknown)
    request.seed(o.seed);
    request.max_evaluations(o.max_evaluations);
    // 0 = no limit of that kind, as `trajswarm plan` sends them. No parameter_names/values: the
    // algorithm's defaults.
    request.max_iterations(0);
    request.max_wall_seconds(0.0);
    request.target_cost(0.0);
    request.stall_iterations(0);
    return request;
}

// --- 5. DDS entities: topics, one writer per topic we publish, one reader per topic we follow --

struct Endpoints {
    dds::DataWriter* requests = nullptr;
    dds::DataWriter* cancels = nullptr;
    dds::DataReader* statuses = nullptr;
    dds::DataReader* progress = nullptr;
    dds::DataReader* bests = nullptr;
};

Endpoints create_endpoints(dds::DomainParticipant* p) {
    // Topic names as in common/dds/include/trajswarm/dds/topics.hpp.
    dds::Topic* request_topic =
        make_topic<trajswarm_idl::PlanRequestPubSubType>(p, "trajswarm/plan_request");
    dds::Topic* cancel_topic =
        make_topic<trajswarm_idl::CancelRequestPubSubType>(p, "trajswarm/cancel_request");
    dds::Topic* status_topic =
        make_topic<trajswarm_idl::PlanStatusPubSubType>(p, "trajswarm/plan_status");
    dds::Topic* progress_topic =
        make_topic<trajswarm_idl::ProgressPubSubType>(p, "trajswarm/progress");
    dds::Topic* best_topic =
        make_topic<trajswarm_idl::BestTrajectoryPubSubType>(p, "trajswarm/best_trajectory");

    dds::Publisher* publisher =
        not_null(p->create_publisher(dds::PUBLISHER_QOS_DEFAULT), "create_publisher");
    dds::Subscriber* subscriber =
        not_null(p->create_subscriber(dds::SUBSCRIBER_QOS_DEFAULT), "create_subscriber");
    Endpoints e;
    e.requests = not_null(publisher->create_datawriter(request_topic, request_writer_qos()),
                          "PlanRequest writer");
    e.cancels = not_null(publisher->create_datawriter(cancel_topic, request_writer_qos()),
                         "CancelRequest writer");
    e.statuses = not_null(subscriber->create_datareader(status_topic, latest_state_reader_qos()),
                          "PlanStatus reader");
    e.progress = not_null(subscriber->create_datareader(progress_topic, periodic_reader_qos()),
                          "Progress reader");
    e.bests = not_null(subscriber->create_datareader(best_topic, latest_state_reader_qos()),
                       "BestTrajectory reader");
    return e;
}

// --- 6. Submit ----------------------------------------------------------------------------------

// (Fast DDS takes the sample by non-const pointer, hence the non-const request.)
void submit(const Options& o, const Endpoints& e, trajswarm_idl::PlanRequest& request) {
    // Progress is VOLATILE: wait (a little) until the coordinator's writers are matched, or its
    // first reports go to nobody. The request itself is durable and may be written at any time.
    const Clock::time_point start = Clock::now();
    while (!(matched(e.statuses) && matched(e.progress) && matched(e.bests)) &&
           seconds_since(start) < std::min(10.0, o.timeout_seconds) && !g_interrupted) {
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    if (!matched(e.statuses)) {
        std::printf("note: no coordinator seen on domain %d yet; waiting for one\n", o.domain);
    }
    // Trap: write(&sample) returns bool (true = written); write(&sample, HANDLE_NIL) returns a
    // ReturnCode_t. Comparing that bool with RETCODE_OK reads success as failure.
    const ReturnCode code = e.requests->write(&request, dds::HANDLE_NIL);
    if (code != ReturnCode::RETCODE_OK) {
        throw std::runtime_error("writing the PlanRequest failed (return code " +
                                 std::to_string(code()) + ")");
    }
    std::printf("submitted request '%s' (client '%s', %s, seed %llu, %llu evaluations)\n",
                o.request_id.c_str(), o.client_id.c_str(), o.algorithm.c_str(),
                static_cast<unsigned long long>(o.seed),
                static_cast<unsigned long long>(o.max_evaluations));
}

// --- 7. Watch until a terminal status ----------------------------------------------------------

struct Outcome {
    trajswarm_idl::PlanStatus final_status;  // terminal (or our own FAILED verdict)
    trajswarm_idl::BestTrajectory last_best;
    std::size_t progress_count = 0;
    std::size_t best_count = 0;
    bool cancel_sent = false;
};

Outcome watch(const Options& o, const Endpoints& e, Clock::time_point start) {
    // One thread, no listeners: a WaitSet wakes us when any reader has data (and at least every
    // 200 ms, to check the timeout). Listener callbacks run on Fast DDS's threads, where writing
    // stalls reliable writers.
    dds::WaitSet waitset;
    for (dds::DataReader* reader : {e.statuses, e.progress, e.bests}) {
        reader->get_statuscondition().set_enabled_statuses(dds::StatusMask::data_available());
        waitset.attach_condition(reader->get_statuscondition());
    }
    Outcome out;
    Coordinator coordinator;
    auto handle_progress_and_bests = [&] {
        for (const auto& progress :
             take_ours<trajswarm_idl::Progress>(e.progress, o.request_id, coordinator, false)) {
            ++out.progress_count;
            print_progress(progress);
        }
        for (auto& best :
             take_ours<trajswarm_idl::BestTrajectory>(e.bests, o.request_id, coordinator, false)) {
            ++out.best_count;
            print_best(best);
            out.last_best = std::move(best);
        }
    };

    bool heard = false;  // any status of ours seen: a coordinator is handling the request
    bool finished = false;
    trajswarm_idl::PlanState state = trajswarm_idl::RECEIVED;
    Clock::time_point cancel_time;
    while (!finished) {
        dds::ConditionSeq active;
        waitset.wait(active, eprosima::fastrtps::Duration_t(0, 200000000));  // data, or 200 ms
        handle_progress_and_bests();
        for (const auto& status :
             take_ours<trajswarm_idl::PlanStatus>(e.statuses, o.request_id, coordinator, true)) {
            if (!status.client_id().empty() && status.client_id() != o.client_id) {
                // Another client used our request id. If the coordinator turned *its* request
                // away, that status is not about ours: skip it. Otherwise the id was taken
                // first by the other client, and ours is the duplicate.
                if (status.state() == trajswarm_idl::REJECTED &&
                    status.reason().rfind("duplicate request id", 0) == 0) {
                    continue;
                }
                out.final_status.state(trajswarm_idl::REJECTED);
                out.final_status.reason("request id '" + o.request_id + "' is in use by client '" +
                                        status.client_id() + "'");
                return out;
            }
            if (!heard || status.state() != state) {
                heard = true;
                state = status.state();
                std::printf("status: %s%s%s\n", state_name(state),
                            status.reason().empty() ? "" : ": ", status.reason().c_str());
            }
            if (is_terminal(status.state())) {
                out.final_status = status;
                finished = true;
                break;
            }
        }
        if (finished)
            break;
        const bool give_up = g_interrupted || seconds_since(start) > o.timeout_seconds;
        const char* why = g_interrupted ? "interrupted" : "timed out";
        if (give_up && !heard) {  // no coordinator has answered: nobody to cancel
            out.final_status.state(trajswarm_idl::FAILED);
            out.final_status.reason(std::string(why) + " before any coordinator answered");
            return out;
        }
        if (give_up && !out.cancel_sent) {
            // Ask the coordinator to stop; it confirms with CANCELLED (waited for below).
            std::fprintf(stderr, "%s: cancelling request '%s'\n", why, o.request_id.c_str());
            trajswarm_idl::CancelRequest cancel;
            cancel.request_id(o.request_id);
            cancel.client_id(o.client_id);
            if (e.cancels->write(&cancel, dds::HANDLE_NIL) != ReturnCode::RETCODE_OK) {
                throw std::runtime_error("writing the CancelRequest failed");
            }
            out.cancel_sent = true;
            cancel_time = Clock::now();
        }
        if (out.cancel_sent && seconds_since(cancel_time) > 10.0) {
            out.final_status.state(trajswarm_idl::FAILED);
            out.final_status.reason(std::string(why) + "; no coordinator confirmed the cancel");
            return out;
        }
    }

    // The coordinator writes the final BestTrajectory just before the terminal status, but on
    // another topic: it may arrive a moment after. Wait for it (at most 1 s).
    const Clock::time_point ended = Clock::now();
    while (out.final_status.state() != trajswarm_idl::REJECTED &&
           !(out.best_count > 0 && out.last_best.evaluations() == out.final_status.evaluations()) &&
           seconds_since(ended) < 1.0) {
        dds::ConditionSeq active;
        waitset.wait(active, eprosima::fastrtps::Duration_t(0, 100000000));
        handle_progress_and_bests();
    }
    return out;
}

// --- 8. Outcome ----------------------------------------------------------------------------------

int report(const Options& o, const Outcome& out) {
    const trajswarm_idl::PlanStatus& s = out.final_status;
    std::printf("state: %s\n", state_name(s.state()));
    if (!s.reason().empty())
        std::printf("reason: %s\n", s.reason().c_str());
    if (s.has_summary() && !s.summary().decision().empty()) {
        // The cost the optimiser ranked for the best decision vector; %.17g prints every bit of
        // a double (an in-process run's result.json reports the same value as cost.total).
        std::printf("best cost: %.17g\n", s.summary().best_cost());
    } else {
        std::printf("best cost: none\n");
    }
    std::printf("evaluations: %llu\n", static_cast<unsigned long long>(s.evaluations()));
    std::printf("iterations: %llu\n", static_cast<unsigned long long>(s.iteration()));
    std::printf("progress samples received: %zu\n", out.progress_count);
    std::printf("best-trajectory samples received: %zu\n", out.best_count);

    switch (s.state()) {
        case trajswarm_idl::SUCCEEDED:
            return 0;
        case trajswarm_idl::REJECTED:
            std::fprintf(stderr, "error: request '%s' rejected: %s\n", o.request_id.c_str(),
                         s.reason().c_str());
            return kUsageExit;
        default:
            std::fprintf(stderr, "error: request '%s' ended %s%s%s\n", o.request_id.c_str(),
                         state_name(s.state()), s.reason().empty() ? "" : ": ", s.reason().c_str());
            return kFailureExit;
    }
}

int run(const Options& o) {
    trajswarm_idl::PlanRequest request = make_request(o);  // bad files fail before DDS starts
    const dds::DomainParticipantQos participant_qos = load_participant_qos(o.profile);
    Participant participant;
    participant.p = not_null(dds::DomainParticipantFactory::get_instance()->create_participant(
                                 o.domain, participant_qos),
                             "create_participant");
    // Readers exist before the request is written, so that nothing about it can be missed.
    const Endpoints endpoints = create_endpoints(participant.p);
    const Clock::time_point start = Clock::now();
    submit(o, endpoints, request);
    const Outcome outcome = watch(o, endpoints, start);

    // Instance hygiene: we are done with our request. Dispose it, so that the writer's history
    // (and a coordinator that joins later) no longer holds it, and let the disposal reach them.
    endpoints.requests->dispose(&request, dds::HANDLE_NIL);
    if (outcome.cancel_sent) {
        trajswarm_idl::CancelRequest cancel;
        cancel.request_id(o.request_id);
        endpoints.cancels->dispose(&cancel, dds::HANDLE_NIL);
    }
    endpoints.requests->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(1, 0));
    return report(o, outcome);
}

}  // namespace

int main(int argc, char** argv) {
    std::signal(SIGINT, [](int) { g_interrupted = true; });
    std::signal(SIGTERM, [](int) { g_interrupted = true; });
    try {
        return run(parse_options(argc, argv));
    } catch (const UsageError& e) {
        std::fprintf(stderr, "error: %s\n", e.what());
        return kUsageExit;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "error: %s\n", e.what());
        return kFailureExit;
    }
}
