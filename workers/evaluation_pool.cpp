#include "workers/evaluation_pool.hpp"

#include <exception>
#include <utility>

#include <spdlog/spdlog.h>

#include "protocol/wire.hpp"
#include "trajswarm/core/error.hpp"

namespace trajswarm::worker {

using Clock = std::chrono::steady_clock;

struct EvaluationPool::Job {
    std::shared_ptr<CachedProblem> problem;
    trajswarm_idl::CandidateBatch batch;
    trajswarm_idl::EvaluationBatch result;  // each thread writes the costs of its candidates
    std::size_t candidates = 0;
    std::size_t next = 0;      // next candidate to hand out (under the pool's mutex)
    std::size_t finished = 0;  // candidates done (under the pool's mutex)
    bool failed = false;       // an evaluation threw: the batch is not answered
    Clock::time_point started;
};

namespace {

trajswarm_idl::EvaluationBatch empty_result(const trajswarm_idl::CandidateBatch& batch,
                                            const std::string& worker_id, std::size_t n) {
    trajswarm_idl::EvaluationBatch result;
    result.request_id(batch.request_id());
    result.problem_revision(batch.problem_revision());
    result.iteration(batch.iteration());
    result.batch_id(batch.batch_id());
    result.worker_id(worker_id);
    result.candidate_ids(batch.candidate_ids());
    result.costs().resize(n);
    result.evaluation_seconds(0.0);
    return result;
}

}  // namespace

std::chrono::microseconds EvaluationPool::checked_idle_spin(std::chrono::microseconds idle_spin) {
    if (idle_spin < std::chrono::microseconds{0} || idle_spin > kMaxIdleSpin)
        throw Error("idle spin must be between 0 and " + std::to_string(kMaxIdleSpin.count()) +
                    " us, not " + std::to_string(idle_spin.count()));
    return idle_spin;
}

EvaluationPool::EvaluationPool(std::size_t threads, std::string worker_id, Completion on_done,
                               std::chrono::microseconds idle_spin)
    : worker_id_(std::move(worker_id)), on_done_(std::move(on_done)), idle_spin_(idle_spin) {
    if (threads < 1)
        throw Error("evaluation pool: at least one thread is needed");
    checked_idle_spin(idle_spin);
    threads_.reserve(threads);
    for (std::size_t k = 0; k < threads; ++k)
        threads_.emplace_back([this, k] { run_thread(k); });
}

EvaluationPool::~EvaluationPool() {
    {
        std::lock_guard<std::mutex> lock(mutex_);
        stopping_ = true;
        queue_.clear();
        publish_queue_size();
    }
    work_available_.notify_all();
    for (auto& thread : threads_)
        thread.join();
}

void EvaluationPool::submit(std::shared_ptr<CachedProblem> problem,
                            trajswarm_idl::CandidateBatch batch) {
    if (!problem || !problem->ok() || problem->workspaces.size() < threads_.size())
        throw Error("evaluation pool: problem without a model or a workspace per thread");
    auto job = std::make_shared<Job>();
    job->candidates = batch.candidate_ids().size();
    job->result = empty_result(batch, worker_id_, job->candidates);
    job->problem = std::move(problem);
    job->batch = std::move(batch);
    if (job->candidates == 0) {
        on_done_(std::move(job->result));
        return;
    }
    {
        std::lock_guard<std::mutex> lock(mutex_);
        queue_.push_back(std::move(job));
        publish_queue_size();
        ++outstanding_;
    }
    work_available_.notify_all();
}

std::size_t EvaluationPool::discard_unstarted() {
    std::lock_guard<std::mutex> lock(mutex_);
    std::size_t discarded = 0;
    for (auto it = queue_.begin(); it != queue_.end();) {
        if ((*it)->next == 0) {
            it = queue_.erase(it);
            ++discarded;
        } else {
            ++it;
        }
    }
    publish_queue_size();
    outstanding_ -= discarded;
    if (outstanding_ == 0)
        idle_.notify_all();
    return discarded;
}

std::size_t EvaluationPool::outstanding() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return outstanding_;
}

bool EvaluationPool::wait_until_idle(std::chrono::milliseconds timeout) {
    std::unique_lock<std::mutex> lock(mutex_);
    return idle_.wait_for(lock, timeout, [&] { return outstanding_ == 0; });
}

EvaluationPool::Counters EvaluationPool::counters() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return {evaluations_, std::chrono::duration<double>(busy_).count()};
}

EvaluationPool::IdleCounters EvaluationPool::idle_counters() const {
    return {spins_.load(), spins_that_found_work_.load(), polls_.load(), sleeps_.load()};
}

void EvaluationPool::spin_until_queued() const {
    spins_.fetch_add(1, std::memory_order_relaxed);
    const auto until = Clock::now() + idle_spin_;
    while (queued_.load(std::memory_order_acquire) == 0 && !stopping_.load() &&
           Clock::now() < until) {
        polls_.fetch_add(1, std::memory_order_relaxed);
        std::this_thread::yield();
    }
    if (queued_.load(std::memory_order_acquire) != 0)
        spins_that_found_work_.fetch_add(1, std::memory_order_relaxed);
}

void EvaluationPool::run_thread(std::size_t index) {
    std::unique_lock<std::mutex> lock(mutex_);
    bool evaluated = false;  // spin only after work: an idle pool sleeps
    while (true) {
        if (evaluated && idle_spin_.count() > 0 && queue_.empty() && !stopping_) {
            lock.unlock();
            spin_until_queued();
            lock.lock();
        }
        evaluated = false;
        if (!stopping_ && queue_.empty())
            sleeps_.fetch_add(1, std::memory_order_relaxed);
        work_available_.wait(lock, [&] { return stopping_ || !queue_.empty(); });
        if (stopping_)
            return;
        std::shared_ptr<Job> job = queue_.front();
        const std::size_t i = job->next++;
        if (i == 0)
            job->started = Clock::now();
        if (job->next == job->candidates) {
            queue_.pop_front();
            publish_queue_size();
        }
        lock.unlock();

        const auto dimension = static_cast<std::size_t>(job->batch.dimension());
        const auto begin = Clock::now();
        bool ok = true;
        try {
            const CostBreakdown cost =
                evaluate(*job->problem->model, job->batch.values().data() + i * dimension,
                         *job->problem->workspaces[index]);
            job->result.costs()[i] = coordinator::to_wire(cost);
        } catch (const std::exception& e) {
            ok = false;
            spdlog::error("request {} batch {}: evaluating candidate {} failed: {}",
                          job->batch.request_id(), job->batch.batch_id(),
                          job->batch.candidate_ids()[i], e.what());
        }
        const auto end = Clock::now();

        lock.lock();
        evaluated = true;
        busy_ += end - begin;
        ++evaluations_;
        job->failed = job->failed || !ok;
        if (++job->finished == job->candidates)
            finish(*job, lock);
    }
}

void EvaluationPool::finish(Job& job, std::unique_lock<std::mutex>& lock) {
    job.result.evaluation_seconds(
        std::chrono::duration<double>(Clock::now() - job.started).count());
    // The completion queues the result elsewhere: never hold the pool's lock while calling out.
    lock.unlock();
    if (!job.failed)
        on_done_(std::move(job.result));
    lock.lock();
    if (--outstanding_ == 0)
        idle_.notify_all();
}

}  // namespace trajswarm::worker
