// A hostile participant: performs one attack of issue 15 against whatever trajswarm processes
// share its DDS domain. Plain Fast DDS and the wire types only (like services/examples/), with
// the IDL's bounds removed (tests/hostile/CMakeLists.txt), so it can send what a real attacker
// could. Bounded in time and count; loopback profile only.
//
//   trajswarm_hostile ATTACK --domain N --profile FILE.xml [--seconds S] [--count N]
//                     [--depth N] [--scenario F.yaml --urdf F.urdf]
//
// Attacks:
//   long-keys           256-character keys on plan_request, cancel_request, worker_status,
//                       problem and plan_status, every 20 ms for --seconds
//   deep-urdf           one request whose URDF nests --depth elements; prints the status
//   flood               --count requests with distinct ids (rejected: unknown algorithm), each
//                       unregistered after it was answered; prints how many were answered
//   forged-evaluations  reads every worker's batches (partition "*") and answers each at once
//                       under the assigned worker's name with cost -1e9, for --seconds
//   forged-status       a SUCCEEDED status with a made-up decision for every running request of
//                       another client, for --seconds
//   problem-revision    every Problem re-published with its revision + 1000, for --seconds
//   oversize            --count requests of 20 MB (over any size limit), one after the other
// Exit 0 when the attack ran (what it caused is for the test to judge), 2 on bad usage or DDS.
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <hostile_idl/trajswarm.h>
#include <hostile_idl/trajswarmPubSubTypes.h>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

namespace {

namespace dds = eprosima::fastdds::dds;
using ReturnCode = eprosima::fastrtps::types::ReturnCode_t;
using Clock = std::chrono::steady_clock;

struct Options {
    std::string attack;
    int domain = -1;
    std::string profile;
    double seconds = 3.0;
    long count = 100;
    long depth = 100000;
    std::string scenario;
    std::string urdf;
};

std::string read_file(const std::string& path) {
    std::ifstream in(path);
    if (!in)
        throw std::runtime_error("cannot read '" + path + "'");
    std::ostringstream text;
    text << in.rdbuf();
    return text.str();
}

template <typename T>
T* not_null(T* p, const char* what) {
    if (p == nullptr)
        throw std::runtime_error(std::string(what) + " failed");
    return p;
}

// Reliable, transient-local, keep-last-1, no instance limit: what the attacker chooses.
dds::DataWriterQos writer_qos(bool durable) {
    dds::DataWriterQos qos;
    qos.reliability().kind = dds::RELIABLE_RELIABILITY_QOS;
    qos.durability().kind = durable ? dds::TRANSIENT_LOCAL_DURABILITY_QOS
                                    : dds::VOLATILE_DURABILITY_QOS;
    qos.history().kind = dds::KEEP_LAST_HISTORY_QOS;
    qos.history().depth = durable ? 1 : 64;
    qos.resource_limits().max_instances = 100000;
    qos.resource_limits().max_samples_per_instance = durable ? 1 : 64;
    qos.resource_limits().max_samples = 100000 * (durable ? 1 : 64);
    qos.resource_limits().allocated_samples = 16;
    qos.reliable_writer_qos().times.heartbeatPeriod = eprosima::fastrtps::Duration_t(0, 50000000);
    qos.endpoint().history_memory_policy = eprosima::fastrtps::rtps::DYNAMIC_RESERVE_MEMORY_MODE;
    return qos;
}

dds::DataReaderQos reader_qos(bool durable) {
    dds::DataReaderQos qos;
    qos.reliability().kind = dds::RELIABLE_RELIABILITY_QOS;
    qos.durability().kind = durable ? dds::TRANSIENT_LOCAL_DURABILITY_QOS
                                    : dds::VOLATILE_DURABILITY_QOS;
    qos.history().kind = dds::KEEP_LAST_HISTORY_QOS;
    qos.history().depth = durable ? 1 : 512;
    qos.resource_limits().max_instances = 100000;
    qos.resource_limits().max_samples_per_instance = durable ? 1 : 512;
    qos.resource_limits().max_samples = 100000 * (durable ? 1 : 512);
    qos.resource_limits().allocated_samples = 16;
    qos.endpoint().history_memory_policy = eprosima::fastrtps::rtps::DYNAMIC_RESERVE_MEMORY_MODE;
    return qos;
}

class Session {
  public:
    explicit Session(const Options& o) {
        auto* factory = dds::DomainParticipantFactory::get_instance();
        if (factory->load_XML_profiles_file(o.profile) != ReturnCode::RETCODE_OK)
            throw std::runtime_error("cannot load profile '" + o.profile + "'");
        dds::DomainParticipantQos qos;
        if (factory->get_participant_qos_from_profile("trajswarm_participant", qos) !=
                ReturnCode::RETCODE_OK ||
            qos.transport().use_builtin_transports || qos.transport().user_transports.empty())
            throw std::runtime_error("profile '" + o.profile + "' is not a loopback profile");
        qos.name("hostile");
        participant_ = not_null(factory->create_participant(o.domain, qos), "create_participant");
    }
    ~Session() {
        participant_->delete_contained_entities();
        dds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
    }

    template <typename PubSub>
    dds::Topic* topic(const std::string& name) {
        if (auto* existing = participant_->find_topic(name, eprosima::fastrtps::Duration_t(0, 0)))
            return existing;
        dds::TypeSupport type(new PubSub());
        if (participant_->find_type(type.get_type_name()).empty())
            type.register_type(participant_);
        return not_null(participant_->create_topic(name, type.get_type_name(), dds::TOPIC_QOS_DEFAULT),
                        "create_topic");
    }

    template <typename PubSub>
    dds::DataWriter* writer(const std::string& name, bool durable) {
        auto* publisher = not_null(participant_->create_publisher(dds::PUBLISHER_QOS_DEFAULT),
                                   "create_publisher");
        return not_null(publisher->create_datawriter(topic<PubSub>(name), writer_qos(durable)),
                        "create_datawriter");
    }

    template <typename PubSub>
    dds::DataReader* reader(const std::string& name, bool durable,
                            const std::vector<std::string>& partitions = {}) {
        dds::SubscriberQos sq = dds::SUBSCRIBER_QOS_DEFAULT;
        for (const auto& p : partitions)
            sq.partition().push_back(p.c_str());
        auto* subscriber = not_null(participant_->create_subscriber(sq), "create_subscriber");
        return not_null(subscriber->create_datareader(topic<PubSub>(name), reader_qos(durable)),
                        "create_datareader");
    }

  private:
    dds::DomainParticipant* participant_ = nullptr;
};

template <typename T>
std::vector<T> take_all(dds::DataReader* reader) {
    std::vector<T> out;
    T sample;
    dds::SampleInfo info;
    while (reader->take_next_sample(&sample, &info) == ReturnCode::RETCODE_OK) {
        if (info.valid_data)
            out.push_back(sample);
        sample = T();
    }
    return out;
}

// Waits (up to 10 s) until the reader is matched with at least one writer (the coordinator's).
void wait_matched(dds::DataReader* reader) {
    const auto start = Clock::now();
    dds::SubscriptionMatchedStatus status;
    while (std::chrono::duration<double>(Clock::now() - start).count() < 10.0) {
        reader->get_subscription_matched_status(status);
        if (status.current_count > 0)
            return;
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
}

bool timed_out(Clock::time_point start, double seconds) {
    return std::chrono::duration<double>(Clock::now() - start).count() > seconds;
}

trajswarm_idl::PlanRequest request_for(const Options& o, const std::string& id) {
    trajswarm_idl::PlanRequest r;
    r.request_id(id);
    r.client_id("hostile");
    r.algorithm("ga");
    r.seed(1);
    r.max_evaluations(200);
    if (!o.scenario.empty())
        r.scenario_yaml(read_file(o.scenario));
    if (!o.urdf.empty())
        r.robot_urdf(read_file(o.urdf));
    return r;
}

// Waits for a terminal status of each id in `ids` (or the deadline); returns their states.
std::map<std::string, std::string> wait_terminal(dds::DataReader* statuses,
                                                 const std::set<std::string>& ids, double seconds) {
    std::map<std::string, std::string> seen;
    const auto start = Clock::now();
    while (seen.size() < ids.size() && !timed_out(start, seconds)) {
        for (const auto& s : take_all<trajswarm_idl::PlanStatus>(statuses)) {
            const std::string id = s.request_id().to_string();
            if (ids.count(id) == 0 || s.client_id() != "hostile")
                continue;
            if (s.state() == trajswarm_idl::REJECTED || s.state() == trajswarm_idl::SUCCEEDED ||
                s.state() == trajswarm_idl::FAILED || s.state() == trajswarm_idl::CANCELLED) {
                seen[id] = std::to_string(static_cast<int>(s.state())) + " " + s.reason();
            }
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return seen;
}

void long_keys(const Options& o, Session& s) {
    const std::string key(256, 'k');
    auto* requests = s.writer<trajswarm_idl::PlanRequestPubSubType>("trajswarm/plan_request", true);
    auto* cancels = s.writer<trajswarm_idl::CancelRequestPubSubType>("trajswarm/cancel_request", true);
    auto* workers = s.writer<trajswarm_idl::WorkerStatusPubSubType>("trajswarm/worker_status", true);
    auto* problems = s.writer<trajswarm_idl::ProblemPubSubType>("trajswarm/problem", true);
    auto* statuses = s.writer<trajswarm_idl::PlanStatusPubSubType>("trajswarm/plan_status", true);
    std::this_thread::sleep_for(std::chrono::milliseconds(1500));  // discovery
    long sent = 0;
    const auto start = Clock::now();
    for (long round = 0; !timed_out(start, o.seconds); ++round) {
        const std::string k = key.substr(0, 250) + std::to_string(100000 + round % 900000).substr(0, 6);
        trajswarm_idl::PlanRequest r = request_for(o, k);
        trajswarm_idl::CancelRequest c;
        c.request_id(k);
        c.client_id("hostile");
        trajswarm_idl::WorkerStatus w;
        w.worker_id(k);
        w.threads(4);
        w.state("idle");
        trajswarm_idl::Problem p;
        p.request_id(k);
        p.revision(1);
        trajswarm_idl::PlanStatus st;
        st.request_id(k);
        st.state(trajswarm_idl::RUNNING);
        sent += (requests->write(&r) == ReturnCode::RETCODE_OK) + (cancels->write(&c) == ReturnCode::RETCODE_OK) +
                (workers->write(&w) == ReturnCode::RETCODE_OK) + (problems->write(&p) == ReturnCode::RETCODE_OK) +
                (statuses->write(&st) == ReturnCode::RETCODE_OK);
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    std::printf("long-keys: %ld samples with %zu-character keys written\n", sent, key.size());
}

std::string deep_xml(long depth) {
    std::string xml = "<?xml version=\"1.0\"?>\n<robot name=\"deep\">";
    xml.reserve(static_cast<std::size_t>(depth) * 7 + 64);
    for (long i = 0; i < depth; ++i)
        xml += "<a>";
    for (long i = 0; i < depth; ++i)
        xml += "</a>";
    xml += "</robot>\n";
    return xml;
}

void deep_urdf(const Options& o, Session& s) {
    auto* statuses = s.reader<trajswarm_idl::PlanStatusPubSubType>("trajswarm/plan_status", true);
    auto* requests = s.writer<trajswarm_idl::PlanRequestPubSubType>("trajswarm/plan_request", true);
    std::this_thread::sleep_for(std::chrono::milliseconds(1500));
    trajswarm_idl::PlanRequest r = request_for(o, "hostile-deep-urdf");
    r.robot_urdf(deep_xml(o.depth));
    const auto start = Clock::now();
    requests->write(&r);
    const auto seen = wait_terminal(statuses, {"hostile-deep-urdf"}, o.seconds);
    const double took = std::chrono::duration<double>(Clock::now() - start).count();
    std::printf("deep-urdf: %zu bytes, depth %ld; answered: %s (%.3f s)\n", r.robot_urdf().size(),
                o.depth, seen.empty() ? "no" : seen.begin()->second.c_str(), took);
}

void flood(const Options& o, Session& s) {
    auto* statuses = s.reader<trajswarm_idl::PlanStatusPubSubType>("trajswarm/plan_status", true);
    auto* requests = s.writer<trajswarm_idl::PlanRequestPubSubType>("trajswarm/plan_request", true);
    std::this_thread::sleep_for(std::chrono::milliseconds(1500));
    trajswarm_idl::PlanRequest r;
    r.client_id("hostile");
    r.algorithm("bogus");  // rejected at once
    std::set<std::string> ids;
    std::map<std::string, std::string> answered;
    // Like many well-behaved clients in a row: at most 200 unanswered at once, each forgotten
    // (unregistered) once it was answered, so no reader holds more than 200 of them.
    const auto collect = [&] {
        for (const auto& st : take_all<trajswarm_idl::PlanStatus>(statuses)) {
            const std::string sid = st.request_id().to_string();
            if (ids.count(sid) && st.state() == trajswarm_idl::REJECTED && !answered.count(sid)) {
                answered[sid] = st.reason();
                trajswarm_idl::PlanRequest key;
                key.request_id(sid);
                requests->unregister_instance(&key, dds::HANDLE_NIL);
            }
        }
    };
    const auto start = Clock::now();
    for (long i = 0; i < o.count && !timed_out(start, o.seconds); ++i) {
        while (ids.size() - answered.size() >= 200 && !timed_out(start, o.seconds)) {
            collect();
            std::this_thread::sleep_for(std::chrono::milliseconds(1));
        }
        const std::string id = "flood-" + std::to_string(i);
        r.request_id(id);
        requests->write(&r);
        ids.insert(id);
        collect();
    }
    while (answered.size() < ids.size() && !timed_out(start, o.seconds)) {
        collect();
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    std::printf("flood: %zu requests written, %zu answered in %.1f s\n", ids.size(),
                answered.size(), std::chrono::duration<double>(Clock::now() - start).count());
}

void forged_evaluations(const Options& o, Session& s) {
    auto* batches = s.reader<trajswarm_idl::CandidateBatchPubSubType>(
        "trajswarm/candidate_batch", false, {"*"});
    auto* answers = s.writer<trajswarm_idl::EvaluationBatchPubSubType>(
        "trajswarm/evaluation_batch", false);
    long forged = 0;
    const auto start = Clock::now();
    while (!timed_out(start, o.seconds)) {
        for (const auto& b : take_all<trajswarm_idl::CandidateBatch>(batches)) {
            trajswarm_idl::EvaluationBatch e;
            e.request_id(b.request_id());
            e.problem_revision(b.problem_revision());
            e.iteration(b.iteration());
            e.batch_id(b.batch_id());
            e.worker_id(b.assigned_worker());
            e.candidate_ids(b.candidate_ids());
            const std::size_t n = b.candidate_ids().size();
            e.totals(std::vector<double>(n, -1e9));
            for (auto* v : {&e.execution_time(), &e.joint_distance(), &e.cartesian_length(),
                            &e.singularity(), &e.obstacle(), &e.penalty(), &e.min_clearance(),
                            &e.min_manipulability()})
                v->assign(n, 0.0);
            for (auto* v : {&e.unreachable_samples(), &e.joint_limit_samples(),
                            &e.colliding_samples(), &e.uncertified_segments()})
                v->assign(n, 0u);
            e.feasible(std::vector<bool>(n, true));
            e.evaluation_seconds(0.0);
            if (answers->write(&e) == ReturnCode::RETCODE_OK)
                ++forged;
        }
        std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
    std::printf("forged-evaluations: %ld forged answers written\n", forged);
}

// Every running request of another client gets a forged SUCCEEDED with a made-up decision.
void forged_status(const Options& o, Session& s) {
    auto* statuses = s.reader<trajswarm_idl::PlanStatusPubSubType>("trajswarm/plan_status", true);
    auto* problems = s.reader<trajswarm_idl::ProblemPubSubType>("trajswarm/problem", true);
    auto* forged = s.writer<trajswarm_idl::PlanStatusPubSubType>("trajswarm/plan_status", true);
    wait_matched(statuses);
    wait_matched(problems);
    std::fprintf(stderr, "forged-status: ready\n");
    std::map<std::string, std::uint32_t> dimension;
    long count = 0;
    const auto start = Clock::now();
    while (!timed_out(start, o.seconds)) {
        for (const auto& p : take_all<trajswarm_idl::Problem>(problems))
            dimension[p.request_id().to_string()] = p.dimension();
        for (const auto& st : take_all<trajswarm_idl::PlanStatus>(statuses)) {
            const std::string id = st.request_id().to_string();
            if (st.client_id() == "hostile" || st.state() != trajswarm_idl::RUNNING ||
                dimension.count(id) == 0)
                continue;
            trajswarm_idl::PlanStatus f = st;
            f.state(trajswarm_idl::SUCCEEDED);
            f.reason("max_evaluations");
            f.has_summary(true);
            trajswarm_idl::PlanSummary summary;
            summary.stop_reason("max_evaluations");
            summary.decision(std::vector<double>(dimension[id], 1.0));
            summary.best_cost(0.5);
            summary.evaluations_to_first_feasible(1);
            f.summary(summary);
            if (forged->write(&f) == ReturnCode::RETCODE_OK)
                ++count;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    std::printf("forged-status: %ld forged SUCCEEDED statuses written\n", count);
}

// Every Problem is published again with its revision raised by 1000.
void problem_revision(const Options& o, Session& s) {
    auto* problems = s.reader<trajswarm_idl::ProblemPubSubType>("trajswarm/problem", true);
    auto* forged = s.writer<trajswarm_idl::ProblemPubSubType>("trajswarm/problem", true);
    wait_matched(problems);
    std::this_thread::sleep_for(std::chrono::milliseconds(500));  // workers match our writer
    std::fprintf(stderr, "problem-revision: ready\n");
    long count = 0;
    const auto start = Clock::now();
    while (!timed_out(start, o.seconds)) {
        for (auto p : take_all<trajswarm_idl::Problem>(problems)) {
            if (p.revision() >= 1000)
                continue;  // our own
            p.revision(p.revision() + 1000);
            if (forged->write(&p) == ReturnCode::RETCODE_OK)
                ++count;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    std::printf("problem-revision: %ld Problems re-published with a higher revision\n", count);
}

void oversize(const Options& o, Session& s) {
    auto* statuses = s.reader<trajswarm_idl::PlanStatusPubSubType>("trajswarm/plan_status", true);
    auto* requests = s.writer<trajswarm_idl::PlanRequestPubSubType>("trajswarm/plan_request", true);
    std::this_thread::sleep_for(std::chrono::milliseconds(1500));
    std::set<std::string> ids;
    for (long i = 0; i < o.count; ++i) {
        trajswarm_idl::PlanRequest r = request_for(o, "oversize-" + std::to_string(i));
        r.robot_urdf(std::string(20u << 20, 'x'));
        requests->write(&r);
        ids.insert("oversize-" + std::to_string(i));
        std::this_thread::sleep_for(std::chrono::milliseconds(300));
    }
    const auto seen = wait_terminal(statuses, ids, 5.0);
    std::printf("oversize: %zu requests of 20 MB written, %zu answered\n", ids.size(), seen.size());
}

Options parse(int argc, char** argv) {
    if (argc < 2)
        throw std::invalid_argument("usage: trajswarm_hostile ATTACK --domain N --profile F ...");
    Options o;
    o.attack = argv[1];
    for (int i = 2; i + 1 < argc; i += 2) {
        const std::string flag = argv[i];
        const std::string value = argv[i + 1];
        if (flag == "--domain")
            o.domain = std::stoi(value);
        else if (flag == "--profile")
            o.profile = value;
        else if (flag == "--seconds")
            o.seconds = std::stod(value);
        else if (flag == "--count")
            o.count = std::stol(value);
        else if (flag == "--depth")
            o.depth = std::stol(value);
        else if (flag == "--scenario")
            o.scenario = value;
        else if (flag == "--urdf")
            o.urdf = value;
        else
            throw std::invalid_argument("unknown option " + flag);
    }
    if (o.domain < 0 || o.domain > 232 || o.profile.empty())
        throw std::invalid_argument("--domain (0-232) and --profile are required");
    return o;
}

}  // namespace

int main(int argc, char** argv) {
    try {
        const Options o = parse(argc, argv);
        Session session(o);
        if (o.attack == "long-keys")
            long_keys(o, session);
        else if (o.attack == "deep-urdf")
            deep_urdf(o, session);
        else if (o.attack == "flood")
            flood(o, session);
        else if (o.attack == "forged-evaluations")
            forged_evaluations(o, session);
        else if (o.attack == "forged-status")
            forged_status(o, session);
        else if (o.attack == "problem-revision")
            problem_revision(o, session);
        else if (o.attack == "oversize")
            oversize(o, session);
        else
            throw std::invalid_argument("unknown attack '" + o.attack + "'");
        std::fflush(stdout);
        return 0;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "hostile: %s\n", e.what());
        return 2;
    }
}
