#include "workers/worker.hpp"

#include <sched.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <cstdio>
#include <deque>
#include <map>
#include <mutex>
#include <thread>
#include <utility>
#include <vector>

#include <spdlog/spdlog.h>

#include "trajswarm/core/error.hpp"
#include "trajswarm/dds/keyed_reader.hpp"
#include "trajswarm/dds/participant.hpp"
#include "trajswarm/dds/reader.hpp"
#include "trajswarm/dds/writer.hpp"
#include "workers/batch_triage.hpp"
#include "workers/cached_problem.hpp"
#include "workers/evaluation_pool.hpp"

namespace trajswarm::worker {

namespace {

using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;
using trajswarm_idl::CandidateBatch;
using trajswarm_idl::EvaluationBatch;
using trajswarm_idl::Problem;
using trajswarm_idl::WorkerStatus;

constexpr std::size_t kMaxThreads = 256;
// Problems from a second publisher kept (see Impl::foreign_problem).
constexpr std::size_t kMaxForeignProblems = 16;
// evaluations_per_second is measured over this many heartbeat periods.
constexpr std::size_t kRateWindowHeartbeats = 4;
// How often the loop retries evaluations held back while no evaluation reader is matched.
constexpr milliseconds kOutboxRetry{20};

// 0: one thread per CPU this process may run on (taskset, `--cpus`, a cgroup's cpuset), at most
// kMaxThreads.
std::size_t resolve_threads(std::size_t requested) {
    if (requested == 0) {
        cpu_set_t set;
        CPU_ZERO(&set);
        const int usable = sched_getaffinity(0, sizeof set, &set) == 0
                               ? CPU_COUNT(&set)
                               : static_cast<int>(std::thread::hardware_concurrency());
        return std::clamp<std::size_t>(static_cast<std::size_t>(std::max(usable, 1)), 1,
                                       kMaxThreads);
    }
    if (requested > kMaxThreads) {
        throw Error("worker: " + std::to_string(requested) + " threads requested, at most " +
                    std::to_string(kMaxThreads) + " are allowed");
    }
    return requested;
}

std::string resolve_id(const std::string& requested) {
    std::string id = requested.empty() ? default_worker_id() : requested;
    if (id.size() > dds::kMaxKeyLength) {
        throw Error("worker id '" + id.substr(0, 40) + "...' has " + std::to_string(id.size()) +
                    " characters; at most " + std::to_string(dds::kMaxKeyLength) +
                    " are allowed (it is a DDS key)");
    }
    return id;
}

}  // namespace

std::string default_worker_id() {
    char host[256] = {};
    if (gethostname(host, sizeof(host) - 1) != 0 || host[0] == '\0')
        std::snprintf(host, sizeof(host), "worker");
    return std::string(host) + "-" + std::to_string(getpid());
}

struct Worker::Impl {
    explicit Impl(WorkerOptions worker_options);

    void run();
    void request_stop();

    // Main-loop steps; all run on the thread that called run().
    bool handle_problem_event(dds::InstanceEvent<Problem>& event);
    void route(CandidateBatch batch, const dds::ParticipantId& sender, Clock::time_point now);
    void retry_waiting(Clock::time_point now);
    void expire_waiting(Clock::time_point now);
    void collect_results();
    void flush_outbox(Clock::time_point now);
    void publish_status(const char* forced_state);
    void shutdown();
    Clock::time_point next_wakeup(Clock::time_point next_heartbeat) const;

    const WorkerOptions options;
    const std::string id;
    const std::size_t thread_count;
    const std::chrono::microseconds idle_spin;  // checked before any DDS entity exists

    // Filled by Fast DDS's listeners (problems, batches the listener does not hand to the pool
    // itself) and the pool (results, when no evaluation reader is matched); emptied by the main
    // loop.
    std::mutex mutex;
    std::condition_variable wake;
    std::deque<dds::InstanceEvent<Problem>> problem_events;
    std::deque<dds::Received<CandidateBatch>> arrived;
    std::deque<EvaluationBatch> done;
    // The main loop's `cache` as of its last change, for the batch listener's fast path.
    std::map<std::string, std::shared_ptr<CachedProblem>> listener_cache;
    bool stop_requested = false;

    // Main-loop state.
    struct Waiting {
        CandidateBatch batch;
        dds::ParticipantId sender;
        Clock::time_point since;
    };
    struct Outgoing {
        EvaluationBatch evaluation;
        Clock::time_point since;
    };
    struct Snapshot {
        Clock::time_point time;
        EvaluationPool::Counters counters;
    };
    std::map<std::string, std::shared_ptr<CachedProblem>> cache;
    // The newest Problem from another participant than the cached one's publisher, per request
    // (at most kMaxForeignProblems): a restarted coordinator is another participant, and its
    // Problem is taken once the old one's instance is gone (disposed, or its writer lost).
    std::map<std::string, dds::InstanceEvent<Problem>> foreign_problem;
    std::uint64_t foreign_problems = 0;
    std::uint64_t foreign_batches = 0;     // batches not from their Problem's publisher
    bool adopted_foreign_problem = false;  // listener_cache is stale
    std::deque<Waiting> waiting;           // oldest first
    std::deque<Outgoing> outbox;           // oldest first
    std::deque<Snapshot> history;
    double evaluations_per_second = 0;
    std::uint64_t heartbeat_seq = 0;
    std::atomic<std::uint64_t> published_batches{0};

    // Declared in dependency order: destroyed readers first, participant last.
    dds::ParticipantHandle participant;
    dds::Writer<EvaluationBatch> evaluations;
    dds::Writer<WorkerStatus> status;
    EvaluationPool pool;
    dds::Reader<CandidateBatch> batches;
    dds::KeyedReader<Problem> problems;
};

Worker::Impl::Impl(WorkerOptions worker_options)
    : options(std::move(worker_options)),
      id(resolve_id(options.worker_id)),
      thread_count(resolve_threads(options.threads)),
      idle_spin(EvaluationPool::checked_idle_spin(options.idle_spin)),
      participant(dds::make_participant(options.dds, "worker " + id)),
      evaluations(participant),
      status(participant),
      pool(
          thread_count, id,
          [this](EvaluationBatch&& result) {
              // Published from the pool thread that finished it: no hop through the main
              // loop on the way back (the coordinator waits for it to start the next
              // iteration). Without a matched reader the loop holds it back (flush_outbox).
              if (evaluations.matched_readers() > 0) {
                  try {
                      evaluations.write(result);
                      ++published_batches;
                      return;
                  } catch (const dds::DdsError& e) {
                      spdlog::warn(
                          "request '{}' batch {}: evaluation not published at once "
                          "({}); retrying from the main loop",
                          result.request_id(), result.batch_id(), e.what());
                  }
              }
              {
                  std::lock_guard<std::mutex> lock(mutex);
                  done.push_back(std::move(result));
              }
              wake.notify_one();
          },
          idle_spin),
      // Its own partition (the coordinator's writer for this worker) and the default one (any
      // other sender of batches, such as a test).
      batches(
          participant,
          [this] {
              // A batch for a cached Problem goes from Fast DDS's listener thread straight to
              // the pool: it is queued while the pool still evaluates the previous one, instead
              // of when the main loop next gets a core (on a loaded host, up to a time slice
              // later). Everything else is the main loop's to decide and log.
              std::vector<std::pair<std::shared_ptr<CachedProblem>, CandidateBatch>> ready;
              bool for_loop = false;
              {
                  std::lock_guard<std::mutex> lock(mutex);
                  for (auto& received : batches.take_all_received()) {
                      CandidateBatch& batch = received.sample;
                      const auto cached = listener_cache.find(batch.request_id());
                      if (!stop_requested && cached != listener_cache.end() &&
                          cached->second->publisher == received.sender &&
                          !batch.candidate_ids().empty() &&
                          triage_batch(batch, id, cached->second.get()).action ==
                              BatchAction::kEvaluate) {
                          ready.emplace_back(cached->second, std::move(batch));
                      } else {
                          arrived.push_back(std::move(received));
                          for_loop = true;
                      }
                  }
              }
              for (auto& [problem, batch] : ready) {
                  pool.submit(std::move(problem), std::move(batch));
              }
              if (for_loop)
                  wake.notify_one();
          },
          std::vector<std::string>{"", dds::worker_partition(id)}),
      problems(participant, [this](dds::InstanceEvent<Problem>&& event) {
          {
              std::lock_guard<std::mutex> lock(mutex);
              problem_events.push_back(std::move(event));
          }
          wake.notify_one();
      }) {}

void Worker::Impl::request_stop() {
    {
        std::lock_guard<std::mutex> lock(mutex);
        stop_requested = true;
    }
    wake.notify_one();
}

Clock::time_point Worker::Impl::next_wakeup(Clock::time_point next_heartbeat) const {
    Clock::time_point wakeup = next_heartbeat;
    if (!waiting.empty())
        wakeup = std::min(wakeup, waiting.front().since + options.pending_timeout);
    if (!outbox.empty())
        wakeup = std::min(wakeup, Clock::now() + kOutboxRetry);
    return wakeup;
}

void Worker::Impl::run() {
    spdlog::info("worker '{}': {} evaluation thread(s), DDS domain {}, profile {}", id,
                 thread_count, options.dds.domain, options.dds.profile_path);
    Clock::time_point next_heartbeat = Clock::now();
    while (true) {
        std::deque<dds::InstanceEvent<Problem>> new_problem_events;
        std::deque<dds::Received<CandidateBatch>> new_batches;
        bool stop = false;
        {
            std::unique_lock<std::mutex> lock(mutex);
            wake.wait_until(lock, next_wakeup(next_heartbeat), [&] {
                return stop_requested || !problem_events.empty() || !arrived.empty() ||
                       !done.empty();
            });
            new_problem_events.swap(problem_events);
            new_batches.swap(arrived);
            stop = stop_requested;
        }
        collect_results();
        if (stop)
            break;
        const Clock::time_point now = Clock::now();
        bool cache_changed = false;
        for (auto& event : new_problem_events)
            cache_changed = handle_problem_event(event) || cache_changed;
        if (cache_changed) {
            std::lock_guard<std::mutex> lock(mutex);
            listener_cache = cache;
        }
        // Batches that waited for a Problem go before the ones that just arrived (FIFO).
        if (cache_changed)
            retry_waiting(now);
        for (auto& batch : new_batches)
            route(std::move(batch.sample), batch.sender, now);
        if (adopted_foreign_problem) {
            adopted_foreign_problem = false;
            std::lock_guard<std::mutex> lock(mutex);
            listener_cache = cache;
        }
        expire_waiting(now);
        flush_outbox(now);
        if (Clock::now() >= next_heartbeat) {
            publish_status(nullptr);
            next_heartbeat = std::max(next_heartbeat + options.heartbeat_period, Clock::now());
        }
    }
    shutdown();
}

bool Worker::Impl::handle_problem_event(dds::InstanceEvent<Problem>& event) {
    if (event.kind != dds::InstanceEventKind::kSample) {
        const char* why =
            event.kind == dds::InstanceEventKind::kDisposed ? "disposed" : "left without writers";
        if (event.key.empty() || cache.erase(event.key) == 0) {
            spdlog::debug("a Problem instance {} (not cached)", why);
            return false;
        }
        spdlog::info("problem '{}' {}: forgotten", event.key, why);
        const auto waiting = foreign_problem.find(event.key);
        if (waiting != foreign_problem.end()) {
            dds::InstanceEvent<Problem> next = std::move(waiting->second);
            foreign_problem.erase(waiting);
            handle_problem_event(next);
        }
        return true;
    }
    const Problem& problem = event.sample;
    const auto cached = cache.find(problem.request_id());
    if (cached != cache.end() && cached->second->publisher != event.sender) {
        ++foreign_problems;
        if (foreign_problems <= 10 || foreign_problems % 1000 == 0) {
            spdlog::warn(
                "ignored a Problem for '{}' (revision {}) from {}: it was published by {} ({} so "
                "far)",
                problem.request_id(), problem.revision(), dds::to_string(event.sender),
                dds::to_string(cached->second->publisher), foreign_problems);
        }
        if (foreign_problem.size() < kMaxForeignProblems ||
            foreign_problem.count(problem.request_id()) != 0) {
            foreign_problem[problem.request_id()] = event;
        }
        return false;
    }
    if (cached != cache.end() && cached->second->revision == problem.revision()) {
        spdlog::debug("problem '{}' revision {} received again", problem.request_id(),
                      problem.revision());
        return false;
    }
    auto built = build_cached_problem(problem, thread_count);
    built->publisher = event.sender;
    if (built->ok()) {
        spdlog::info(
            "problem '{}' revision {}: {} decision values, {} samples, {} obstacle(s); built in "
            "{:.1f} ms",
            problem.request_id(), problem.revision(), built->model->dimension(),
            built->model->samples(), built->model->scenario().obstacles.size(),
            1e3 * built->build_seconds);
    } else {
        spdlog::warn("problem '{}' revision {} cannot be built, its batches will be skipped: {}",
                     problem.request_id(), problem.revision(), built->error);
    }
    cache[problem.request_id()] = std::move(built);
    return true;
}

void Worker::Impl::route(CandidateBatch batch, const dds::ParticipantId& sender,
                         Clock::time_point now) {
    // A batch for the revision of the Problem kept aside from a second publisher: that publisher
    // is the request's coordinator now (a restarted one is a new participant, and the killed
    // one's instance may never be reported gone). A forged revision that no batch uses is never
    // adopted.
    const auto aside = foreign_problem.find(batch.request_id());
    if (aside != foreign_problem.end() && aside->second.sender == sender &&
        aside->second.sample.revision() == batch.problem_revision()) {
        dds::InstanceEvent<Problem> next = std::move(aside->second);
        foreign_problem.erase(aside);
        spdlog::info("problem '{}': batches use revision {} of {}: taking it", batch.request_id(),
                     batch.problem_revision(), dds::to_string(next.sender));
        cache.erase(batch.request_id());
        handle_problem_event(next);
        adopted_foreign_problem = true;
    }
    const auto cached = cache.find(batch.request_id());
    // Only the coordinator that published the Problem hands out its work.
    if (cached != cache.end() && cached->second->publisher != sender) {
        if (++foreign_batches <= 10 || foreign_batches % 1000 == 0)
            spdlog::warn(
                "ignored a batch for '{}' from {}: its Problem was published by {} ({} so "
                "far)",
                batch.request_id(), dds::to_string(sender),
                dds::to_string(cached->second->publisher), foreign_batches);
        return;
    }
    const BatchDecision decision =
        triage_batch(batch, id, cached == cache.end() ? nullptr : cached->second.get());
    switch (decision.action) {
        case BatchAction::kEvaluate:
            spdlog::debug("request '{}' batch {}: evaluating {} candidate(s)", batch.request_id(),
                          batch.batch_id(), batch.candidate_ids().size());
            pool.submit(cached->second, std::move(batch));
            return;
        case BatchAction::kNotAssigned:
            spdlog::debug("request '{}' batch {}: {}", batch.request_id(), batch.batch_id(),
                          decision.reason);
            return;
        case BatchAction::kWaitForProblem:
            spdlog::debug("request '{}' batch {}: waiting ({})", batch.request_id(),
                          batch.batch_id(), decision.reason);
            waiting.push_back({std::move(batch), sender, now});
            if (waiting.size() > options.max_pending_batches) {
                const CandidateBatch& oldest = waiting.front().batch;
                spdlog::warn(
                    "request '{}' batch {} dropped: more than {} batches wait for their "
                    "Problem",
                    oldest.request_id(), oldest.batch_id(), options.max_pending_batches);
                waiting.pop_front();
            }
            return;
        case BatchAction::kStale:
            spdlog::debug("request '{}' batch {} dropped: {}", batch.request_id(), batch.batch_id(),
                          decision.reason);
            return;
        case BatchAction::kProblemFailed:
        case BatchAction::kMalformed:
            spdlog::warn("request '{}' batch {} dropped ({}): {}", batch.request_id(),
                         batch.batch_id(), to_string(decision.action), decision.reason);
            return;
    }
}

void Worker::Impl::retry_waiting(Clock::time_point now) {
    std::deque<Waiting> still_waiting;
    while (!waiting.empty()) {
        Waiting entry = std::move(waiting.front());
        waiting.pop_front();
        const auto cached = cache.find(entry.batch.request_id());
        const BatchDecision decision =
            triage_batch(entry.batch, id, cached == cache.end() ? nullptr : cached->second.get());
        if (decision.action == BatchAction::kWaitForProblem) {
            still_waiting.push_back(std::move(entry));
        } else {
            route(std::move(entry.batch), entry.sender, now);
        }
    }
    waiting.swap(still_waiting);
}

void Worker::Impl::expire_waiting(Clock::time_point now) {
    while (!waiting.empty() && waiting.front().since + options.pending_timeout <= now) {
        const CandidateBatch& batch = waiting.front().batch;
        spdlog::warn(
            "request '{}' batch {} dropped: its Problem (revision {}) did not arrive "
            "within {} ms",
            batch.request_id(), batch.batch_id(), batch.problem_revision(),
            options.pending_timeout.count());
        waiting.pop_front();
    }
}

void Worker::Impl::collect_results() {
    std::deque<EvaluationBatch> finished;
    {
        std::lock_guard<std::mutex> lock(mutex);
        finished.swap(done);
    }
    const Clock::time_point now = Clock::now();
    for (auto& evaluation : finished)
        outbox.push_back({std::move(evaluation), now});
}

void Worker::Impl::flush_outbox(Clock::time_point now) {
    // VOLATILE: written before the coordinator's reader is matched, an evaluation would be lost.
    if (evaluations.matched_readers() == 0) {
        while (!outbox.empty() && outbox.front().since + options.pending_timeout <= now) {
            spdlog::warn("request '{}' batch {}: evaluation dropped, no evaluation reader matched",
                         outbox.front().evaluation.request_id(),
                         outbox.front().evaluation.batch_id());
            outbox.pop_front();
        }
        return;
    }
    while (!outbox.empty()) {
        const EvaluationBatch& evaluation = outbox.front().evaluation;
        try {
            evaluations.write(evaluation);
            ++published_batches;
            spdlog::debug("request '{}' batch {}: published ({:.2f} ms)", evaluation.request_id(),
                          evaluation.batch_id(), 1e3 * evaluation.evaluation_seconds());
        } catch (const dds::DdsError& e) {
            spdlog::warn("request '{}' batch {}: evaluation not published: {}",
                         evaluation.request_id(), evaluation.batch_id(), e.what());
        }
        outbox.pop_front();
    }
}

void Worker::Impl::publish_status(const char* forced_state) {
    const Clock::time_point now = Clock::now();
    const EvaluationPool::Counters counters = pool.counters();
    double load = 0;
    bool evaluated_recently = false;
    if (!history.empty()) {
        const Snapshot& last = history.back();
        const double elapsed = std::chrono::duration<double>(now - last.time).count();
        const double busy = counters.busy_seconds - last.counters.busy_seconds;
        if (elapsed > 0)
            load = std::clamp(busy / (static_cast<double>(thread_count) * elapsed), 0.0, 1.0);
        evaluated_recently = counters.evaluations > last.counters.evaluations;
    }
    history.push_back({now, counters});
    if (history.size() > kRateWindowHeartbeats + 1)
        history.pop_front();
    // Capacity: what all threads deliver while busy. Kept while idle, so a coordinator can size
    // deadlines from it at any time.
    const Snapshot& first = history.front();
    const std::uint64_t window_evaluations = counters.evaluations - first.counters.evaluations;
    const double window_busy = counters.busy_seconds - first.counters.busy_seconds;
    if (window_evaluations > 0 && window_busy > 0) {
        evaluations_per_second = static_cast<double>(thread_count) *
                                 static_cast<double>(window_evaluations) / window_busy;
    }

    WorkerStatus sample;
    sample.worker_id(id);
    sample.threads(static_cast<std::uint32_t>(thread_count));
    sample.load(load);
    sample.evaluations_done(counters.evaluations);
    sample.evaluations_per_second(evaluations_per_second);
    if (forced_state != nullptr) {
        sample.state(forced_state);
    } else {
        sample.state(pool.outstanding() > 0 || evaluated_recently ? "evaluating" : "idle");
    }
    sample.heartbeat_seq(++heartbeat_seq);
    try {
        status.write(sample);
    } catch (const dds::DdsError& e) {
        spdlog::warn("worker status not published: {}", e.what());
    }
}

void Worker::Impl::shutdown() {
    publish_status("stopping");
    const std::size_t dropped_waiting = waiting.size();
    waiting.clear();
    const std::size_t discarded = pool.discard_unstarted();
    spdlog::info(
        "worker '{}' stopping: {} started batch(es) to finish; {} queued and {} waiting "
        "batch(es) dropped",
        id, pool.outstanding(), discarded, dropped_waiting);
    const Clock::time_point drain_deadline = Clock::now() + options.drain_timeout;
    while (pool.outstanding() > 0 && Clock::now() < drain_deadline) {
        pool.wait_until_idle(milliseconds(50));
        collect_results();
        flush_outbox(Clock::now());
    }
    if (pool.outstanding() > 0) {
        spdlog::warn("worker '{}': {} batch(es) still running after {} ms, abandoned", id,
                     pool.outstanding(), options.drain_timeout.count());
    }
    collect_results();
    flush_outbox(Clock::now());
    if (!outbox.empty()) {
        spdlog::warn("worker '{}': {} evaluation(s) never published (no reader)", id,
                     outbox.size());
        outbox.clear();
    }
    // Let "stopping" reach the readers before the disposal replaces it in the KEEP_LAST 1 history.
    status.wait_for_acknowledgments(options.acknowledgement_timeout);
    WorkerStatus key;
    key.worker_id(id);
    try {
        status.dispose(key);
    } catch (const dds::DdsError& e) {
        spdlog::warn("worker status not disposed: {}", e.what());
    }
    if (!evaluations.wait_for_acknowledgments(options.acknowledgement_timeout) ||
        !status.wait_for_acknowledgments(options.acknowledgement_timeout)) {
        spdlog::warn("worker '{}': not every reader acknowledged within {} ms", id,
                     options.acknowledgement_timeout.count());
    }
    spdlog::info("worker '{}' stopped: {} evaluations in {} published batch(es)", id,
                 pool.counters().evaluations, published_batches.load());
}

Worker::Worker(WorkerOptions options) : impl_(std::make_unique<Impl>(std::move(options))) {}
Worker::~Worker() = default;

const std::string& Worker::id() const {
    return impl_->id;
}
std::size_t Worker::threads() const {
    return impl_->thread_count;
}
void Worker::run() {
    impl_->run();
}
void Worker::request_stop() {
    impl_->request_stop();
}

}  // namespace trajswarm::worker
