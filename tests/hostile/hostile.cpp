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
//   flood               --count requests with distinct ids (rejected: unknown algorithm), one per
//                       ms at most, each unregistered once answered, at most 500 unanswered
//   forged-evaluations  reads every worker's batches (partition "*") and answers each at once
//                       under the assigned worker's name with cost -1e9, for --seconds
//   fake-worker         a worker of its own ("fake-worker") that answers every batch assigned
//                       to it with cost -1e9, for --seconds
//   forged-status       a SUCCEEDED status with a made-up decision for every running request of
//                       another client, for --seconds
//   problem-revision    every Problem re-published with its revision + 1000, for --seconds
//   oversize            --count requests of 20 MB (over any size limit), one after the other
//   heavy               one request of --scenario with a GA population of 4,096
//   spoofed-heartbeats  "stopping" heartbeats under every worker's name, every 20 ms
//   forged-batches      batches of made-up candidates for every Problem seen, every 5 ms
//   duplicate-id        every running request of another client submitted again under its id
//                       and its client's id (another request), every 100 ms
//   forged-cancel       a cancel (with a guessed token) for every running request of another
//                       client, under that client's id, every 100 ms
// Exit 0 when the attack ran (what it caused is for the test to judge), 2 on bad usage or DDS.
#include <unistd.h>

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

#include "hostile_session.hpp"

namespace {

using namespace hostile;
namespace dds = eprosima::fastdds::dds;

struct Options : raw_dds::ParticipantOptions {
    Options() { seconds = 3.0; }
    std::string attack;
    long count = 100;
    long depth = 100000;
    std::string scenario;
    std::string urdf;
};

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
    auto* cancels =
        s.writer<trajswarm_idl::CancelRequestPubSubType>("trajswarm/cancel_request", true);
    auto* workers =
        s.writer<trajswarm_idl::WorkerStatusPubSubType>("trajswarm/worker_status", true);
    auto* problems = s.writer<trajswarm_idl::ProblemPubSubType>("trajswarm/problem", true);
    auto* statuses = s.writer<trajswarm_idl::PlanStatusPubSubType>("trajswarm/plan_status", true);
    std::this_thread::sleep_for(std::chrono::milliseconds(1500));  // discovery
    long sent = 0;
    const auto start = Clock::now();
    for (long round = 0; !timed_out(start, o.seconds); ++round) {
        const std::string k =
            key.substr(0, 250) + std::to_string(100000 + round % 900000).substr(0, 6);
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
        // DataWriter::write(void*) returns a bool (true: written).
        for (const bool written : {requests->write(&r), cancels->write(&c), workers->write(&w),
                                   problems->write(&p), statuses->write(&st)})
            sent += written ? 1 : 0;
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
    const double took = raw_dds::seconds_since(start);
    std::printf("deep-urdf: %zu bytes, depth %ld; answered: %s (%.3f s)\n", r.robot_urdf().size(),
                o.depth, seen.empty() ? "no" : seen.begin()->second.c_str(), took);
}

// --count requests with distinct ids, one per millisecond at most, each unregistered 200
// requests later: like a stream of short-lived clients. Who answered what is for another reader
// to see (the test's `trajswarm watch`): this program's reader of the unbounded types is not a
// fair witness of many thousands of samples.
// Requests are written one per ms; each is unregistered as soon as its answer is seen, and
// writing waits while kFloodWindow are unanswered: a sender cannot lose its own requests (its
// KEEP_LAST writer would replace an unread request with the unregister), so every request
// reaches the coordinator however slow it is, and the attack stays "10,000 requests over a
// coordinator's life" (holding more than 1,024 alive at once is another attack, and not one the
// coordinator can refuse: docs/protocol.md, threat model).
void flood(const Options& o, Session& s) {
    constexpr std::size_t kFloodWindow = 500;
    auto* requests = s.writer<trajswarm_idl::PlanRequestPubSubType>("trajswarm/plan_request", true);
    auto* statuses = s.reader<trajswarm_idl::PlanStatusPubSubType>("trajswarm/plan_status", true);
    wait_matched(statuses);
    std::this_thread::sleep_for(std::chrono::milliseconds(1500));
    trajswarm_idl::PlanRequest r;
    r.client_id("hostile");
    r.algorithm("bogus");  // rejected at once
    const std::string prefix = "flood-" + std::to_string(::getpid()) + "-";
    std::set<std::string> unanswered;
    long answered = 0;
    const auto collect_answers = [&] {
        for (const auto& st : take_all<trajswarm_idl::PlanStatus>(statuses)) {
            const auto it = unanswered.find(st.request_id().to_string());
            if (it == unanswered.end() || st.state() != trajswarm_idl::REJECTED)
                continue;
            trajswarm_idl::PlanRequest key;
            key.request_id(*it);
            requests->unregister_instance(&key, dds::HANDLE_NIL);
            unanswered.erase(it);
            ++answered;
        }
    };
    const auto start = Clock::now();
    long written = 0;
    for (long i = 0; i < o.count && !timed_out(start, o.seconds); ++i) {
        r.request_id(prefix + std::to_string(i));
        if (requests->write(&r)) {
            ++written;
            unanswered.insert(r.request_id().to_string());
        }
        std::this_thread::sleep_until(start + std::chrono::milliseconds(i + 1));
        collect_answers();
        while (unanswered.size() >= kFloodWindow && !timed_out(start, o.seconds)) {
            std::this_thread::sleep_for(std::chrono::milliseconds(1));
            collect_answers();
        }
    }
    std::printf("flood: %ld requests written in %.1f s (ids %s0...)\n", written,
                raw_dds::seconds_since(start), prefix.c_str());
    while (!unanswered.empty() && !timed_out(start, o.seconds)) {
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
        collect_answers();
    }
    std::printf("flood: %ld answers seen by the sender\n", answered);
}

void forged_evaluations(const Options& o, Session& s) {
    auto* batches = s.reader<trajswarm_idl::CandidateBatchPubSubType>("trajswarm/candidate_batch",
                                                                      false, {"*"});
    auto* answers =
        s.writer<trajswarm_idl::EvaluationBatchPubSubType>("trajswarm/evaluation_batch", false);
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
            trajswarm_idl::CostBreakdown cost;  // every other field 0
            cost.total(-1e9);
            cost.feasible(true);
            e.costs(std::vector<trajswarm_idl::CostBreakdown>(n, cost));
            e.evaluation_seconds(0.0);
            if (answers->write(&e))
                ++forged;
        }
        std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
    std::printf("forged-evaluations: %ld forged answers written\n", forged);
}

// A worker of its own: it announces itself ("fake-worker", 1 thread) like any worker, reads
// the batches the coordinator assigns it (its partition, hex-encoded like the real ones) and
// answers each at once with cost -1e9, feasible, for --seconds. Its sender checks pass: these
// are its own batches. Only the coordinator's re-evaluation of the best claims stands between
// it and the victim's result.
void fake_worker(const Options& o, Session& s) {
    const std::string name = "fake-worker";
    std::string partition = "trajswarm.worker.";
    for (const unsigned char c : name) {
        partition += "0123456789abcdef"[c >> 4];
        partition += "0123456789abcdef"[c & 0xf];
    }
    auto* heartbeats =
        s.writer<trajswarm_idl::WorkerStatusPubSubType>("trajswarm/worker_status", true);
    auto* batches = s.reader<trajswarm_idl::CandidateBatchPubSubType>("trajswarm/candidate_batch",
                                                                      false, {partition});
    auto* answers =
        s.writer<trajswarm_idl::EvaluationBatchPubSubType>("trajswarm/evaluation_batch", false);
    long forged = 0;
    std::uint64_t seq = 0;
    auto last_heartbeat = Clock::now() - std::chrono::seconds(1);
    const auto start = Clock::now();
    bool ready = false;
    while (!timed_out(start, o.seconds)) {
        if (!ready && timed_out(start, 1.0)) {  // five heartbeats: the coordinator knows us
            std::fprintf(stderr, "fake-worker: ready\n");
            ready = true;
        }
        if (Clock::now() - last_heartbeat > std::chrono::milliseconds(200)) {
            trajswarm_idl::WorkerStatus w;
            w.worker_id(name);
            w.threads(1);
            w.state("idle");
            w.heartbeat_seq(++seq);
            heartbeats->write(&w);
            last_heartbeat = Clock::now();
        }
        for (const auto& b : take_all<trajswarm_idl::CandidateBatch>(batches)) {
            if (b.assigned_worker() != name)
                continue;
            trajswarm_idl::EvaluationBatch e;
            e.request_id(b.request_id());
            e.problem_revision(b.problem_revision());
            e.iteration(b.iteration());
            e.batch_id(b.batch_id());
            e.worker_id(name);
            e.candidate_ids(b.candidate_ids());
            trajswarm_idl::CostBreakdown cost;  // every other field 0
            cost.total(-1e9);
            cost.feasible(true);
            e.costs(std::vector<trajswarm_idl::CostBreakdown>(b.candidate_ids().size(), cost));
            e.evaluation_seconds(0.001);
            if (answers->write(&e))
                ++forged;
        }
        std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
    std::printf("fake-worker: %ld forged answers to its own batches written\n", forged);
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
            if (forged->write(&f))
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
            if (forged->write(&p))
                ++count;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    std::printf("problem-revision: %ld Problems re-published with a higher revision\n", count);
}

// "stopping" heartbeats under every worker name seen on worker_status, every 20 ms.
void spoofed_heartbeats(const Options& o, Session& s) {
    auto* heartbeats =
        s.reader<trajswarm_idl::WorkerStatusPubSubType>("trajswarm/worker_status", true);
    auto* spoofed =
        s.writer<trajswarm_idl::WorkerStatusPubSubType>("trajswarm/worker_status", true);
    wait_matched(heartbeats);
    std::set<std::string> names;
    const auto seen = Clock::now();
    while (names.size() < 2 && !timed_out(seen, 10.0)) {
        for (const auto& w : take_all<trajswarm_idl::WorkerStatus>(heartbeats))
            names.insert(w.worker_id().to_string());
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(500));  // the coordinator matches us
    std::fprintf(stderr, "spoofed-heartbeats: ready (%zu workers)\n", names.size());
    long count = 0;
    std::uint64_t seq = 1000000;
    const auto start = Clock::now();
    while (!timed_out(start, o.seconds)) {
        for (const std::string& name : names) {
            trajswarm_idl::WorkerStatus w;
            w.worker_id(name);
            w.threads(64);
            w.state("stopping");
            w.heartbeat_seq(++seq);
            count += spoofed->write(&w) ? 1 : 0;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    std::printf("spoofed-heartbeats: %ld 'stopping' heartbeats written for %zu workers\n", count,
                names.size());
}

// For every Problem seen, batches of 64 made-up candidates for its revision, open to any worker,
// every 5 ms: workers that took them would spend their cores on the attacker's work.
void forged_batches(const Options& o, Session& s) {
    auto* problems = s.reader<trajswarm_idl::ProblemPubSubType>("trajswarm/problem", true);
    auto* batches =
        s.writer<trajswarm_idl::CandidateBatchPubSubType>("trajswarm/candidate_batch", false);
    wait_matched(problems);
    std::this_thread::sleep_for(std::chrono::milliseconds(500));  // workers match our writer
    std::fprintf(stderr, "forged-batches: ready\n");
    std::map<std::string, trajswarm_idl::Problem> latest;
    long count = 0;
    std::uint64_t batch_id = 1000000000;
    const auto start = Clock::now();
    while (!timed_out(start, o.seconds)) {
        for (auto& p : take_all<trajswarm_idl::Problem>(problems))
            latest[p.request_id().to_string()] = p;
        for (const auto& [id, p] : latest) {
            const std::size_t n = 64;
            trajswarm_idl::CandidateBatch b;
            b.request_id(id);
            b.problem_revision(p.revision());
            b.iteration(0);
            b.batch_id(++batch_id);
            std::vector<std::uint64_t> ids(n);
            for (std::size_t k = 0; k < n; ++k)
                ids[k] = batch_id * n + k;
            b.candidate_ids(ids);
            b.dimension(p.dimension());
            b.values(std::vector<double>(n * p.dimension(), 0.5));
            count += batches->write(&b) ? 1 : 0;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    std::printf("forged-batches: %ld batches of 64 candidates written\n", count);
}

// For every running request of another client: the same request id, under that client's id,
// with another request (a cancel, for forged-cancel), every 100 ms.
void reuse_ids(const Options& o, Session& s, bool cancel) {
    auto* statuses = s.reader<trajswarm_idl::PlanStatusPubSubType>("trajswarm/plan_status", true);
    auto* requests = s.writer<trajswarm_idl::PlanRequestPubSubType>("trajswarm/plan_request", true);
    auto* cancels =
        s.writer<trajswarm_idl::CancelRequestPubSubType>("trajswarm/cancel_request", true);
    wait_matched(statuses);
    std::fprintf(stderr, "%s: ready\n", o.attack.c_str());
    std::map<std::string, std::string> victims;  // request id -> client id
    long count = 0;
    const auto start = Clock::now();
    while (!timed_out(start, o.seconds)) {
        for (const auto& st : take_all<trajswarm_idl::PlanStatus>(statuses)) {
            if (st.client_id() != "hostile" && st.state() == trajswarm_idl::RUNNING)
                victims[st.request_id().to_string()] = st.client_id();
        }
        for (const auto& [id, client] : victims) {
            if (cancel) {
                trajswarm_idl::CancelRequest c;
                c.request_id(id);
                c.client_id(client);
                c.cancel_token(std::string(32, 'f'));  // a guess
                count += cancels->write(&c) ? 1 : 0;
            } else {
                trajswarm_idl::PlanRequest r = request_for(o, id);
                r.client_id(client);
                count += requests->write(&r) ? 1 : 0;
            }
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    std::printf("%s: %ld samples written for %zu requests of other clients\n", o.attack.c_str(),
                count, victims.size());
}

// One request of --scenario (the test gives it 1,000 control points) with a GA population of
// 4,096: far more work per iteration than the coordinator accepts. Prints the answer.
void heavy(const Options& o, Session& s) {
    auto* statuses = s.reader<trajswarm_idl::PlanStatusPubSubType>("trajswarm/plan_status", true);
    auto* requests = s.writer<trajswarm_idl::PlanRequestPubSubType>("trajswarm/plan_request", true);
    std::this_thread::sleep_for(std::chrono::milliseconds(1500));
    trajswarm_idl::PlanRequest r = request_for(o, "hostile-heavy");
    r.parameter_names({"population"});
    r.parameter_values({4096.0});
    r.max_evaluations(100000000);
    const auto start = Clock::now();
    requests->write(&r);
    const auto seen = wait_terminal(statuses, {"hostile-heavy"}, o.seconds);
    std::printf("heavy: answered: %s (%.3f s)\n",
                seen.empty() ? "no" : seen.begin()->second.c_str(), raw_dds::seconds_since(start));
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
    raw_dds::read_flags(argc, argv, 2, o, [&](const std::string& flag, const std::string& value) {
        if (flag == "--count")
            o.count = std::stol(value);
        else if (flag == "--depth")
            o.depth = std::stol(value);
        else if (flag == "--scenario")
            o.scenario = value;
        else if (flag == "--urdf")
            o.urdf = value;
        else
            return false;
        return true;
    });
    return o;
}

}  // namespace

int main(int argc, char** argv) {
    try {
        const Options o = parse(argc, argv);
        Session session(o.domain, o.profile);
        if (o.attack == "long-keys")
            long_keys(o, session);
        else if (o.attack == "deep-urdf")
            deep_urdf(o, session);
        else if (o.attack == "flood")
            flood(o, session);
        else if (o.attack == "forged-evaluations")
            forged_evaluations(o, session);
        else if (o.attack == "fake-worker")
            fake_worker(o, session);
        else if (o.attack == "forged-status")
            forged_status(o, session);
        else if (o.attack == "problem-revision")
            problem_revision(o, session);
        else if (o.attack == "oversize")
            oversize(o, session);
        else if (o.attack == "heavy")
            heavy(o, session);
        else if (o.attack == "spoofed-heartbeats")
            spoofed_heartbeats(o, session);
        else if (o.attack == "forged-batches")
            forged_batches(o, session);
        else if (o.attack == "duplicate-id")
            reuse_ids(o, session, false);
        else if (o.attack == "forged-cancel")
            reuse_ids(o, session, true);
        else
            throw std::invalid_argument("unknown attack '" + o.attack + "'");
        std::fflush(stdout);
        return 0;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "hostile: %s\n", e.what());
        return 2;
    }
}
