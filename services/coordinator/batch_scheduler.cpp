#include "batch_scheduler.hpp"

#include <algorithm>

#include "trajswarm/core/error.hpp"

namespace trajswarm::coordinator {

namespace {
// Weight of each new measurement in a worker's average seconds per candidate: about the last 10
// batches count.
constexpr double kWorkerSpeedWeight = 0.1;
// Measured speeds per thread closer than this count as equal.
constexpr double kEqualSpeedRatio = 1.05;
// No candidate is evaluated faster than this (s): a floor for a worker's measured time.
constexpr double kMinSecondsPerCandidate = 1e-7;

std::size_t threads_of(const WorkerSlot& w) {
    return std::max<std::size_t>(1, w.threads);
}

// `n` candidates split by `weight` (positive, finite): one each while there are as many
// candidates as weights (so that every worker stays measured), the rest by largest remainder
// of the proportional split; ties go to the earlier weight.
std::vector<std::size_t> apportion(std::size_t n, const std::vector<double>& weight) {
    double total_weight = 0;
    for (const double w : weight)
        total_weight += w;
    std::vector<std::size_t> share(weight.size(), n >= weight.size() ? 1 : 0);
    const std::size_t rest = n >= weight.size() ? n - weight.size() : n;
    std::vector<double> remainder(weight.size());
    std::size_t given = 0;
    for (std::size_t k = 0; k < weight.size(); ++k) {
        const double exact = static_cast<double>(rest) * weight[k] / total_weight;
        // Speeds are bounded (record() floors the time per candidate), so exact is finite.
        const auto whole = std::min(static_cast<std::size_t>(exact), rest - given);
        share[k] += whole;
        given += whole;
        remainder[k] = exact - static_cast<double>(whole);
    }
    std::vector<std::size_t> order(weight.size());
    for (std::size_t k = 0; k < order.size(); ++k)
        order[k] = k;
    std::stable_sort(order.begin(), order.end(),
                     [&](std::size_t a, std::size_t b) { return remainder[a] > remainder[b]; });
    for (std::size_t i = 0; given < rest; ++i, ++given)
        share[order[i % order.size()]] += 1;
    return share;
}
}  // namespace

BatchScheduler::BatchScheduler(SchedulerConfig config)
    : config_(config), seconds_per_candidate_(config.initial_seconds_per_candidate) {
    if (config_.batch_size == 0 && (config_.batches_per_thread == 0 || config_.max_batch_size == 0))
        throw Error("scheduler: automatic batches need batches_per_thread and max_batch_size >= 1");
}

std::size_t BatchScheduler::batch_size_for(std::size_t candidates,
                                           std::size_t worker_threads) const {
    if (config_.batch_size != 0)
        return config_.batch_size;
    const std::size_t batches =
        config_.batches_per_thread * std::max<std::size_t>(1, worker_threads);
    const std::size_t size = (candidates + batches - 1) / batches;  // ceil
    return std::clamp<std::size_t>(size, 1, config_.max_batch_size);
}

void BatchScheduler::start_iteration(std::uint64_t iteration,
                                     const std::vector<Candidate>& candidates,
                                     std::uint64_t first_batch_id, std::size_t worker_threads) {
    const std::size_t batch_size = batch_size_for(candidates.size(), worker_threads);
    begin_iteration(iteration, first_batch_id);
    for (std::size_t start = 0; start < candidates.size(); start += batch_size) {
        add_batch(candidates, start, std::min(candidates.size(), start + batch_size), "");
    }
}

void BatchScheduler::start_iteration(std::uint64_t iteration,
                                     const std::vector<Candidate>& candidates,
                                     std::uint64_t first_batch_id,
                                     const std::vector<WorkerSlot>& workers) {
    if (config_.batch_size != 0 || workers.empty()) {
        std::size_t total_threads = 0;
        for (const WorkerSlot& w : workers)
            total_threads += threads_of(w);
        start_iteration(iteration, candidates, first_batch_id,
                        std::max<std::size_t>(1, total_threads));
        return;
    }
    const std::vector<std::size_t> share = apportion(candidates.size(), share_weights(workers));
    begin_iteration(iteration, first_batch_id);
    std::size_t begin = 0;
    for (std::size_t k = 0; k < workers.size(); ++k) {
        if (share[k] == 0)
            continue;
        // batches_per_thread x threads batches, fewer if that would leave some empty, more if
        // one would exceed max_batch_size.
        const std::size_t wanted = config_.batches_per_thread * threads_of(workers[k]);
        const std::size_t count =
            std::max(std::min(wanted, share[k]),
                     (share[k] + config_.max_batch_size - 1) / config_.max_batch_size);
        for (std::size_t b = 0; b < count; ++b) {
            // Sizes differ by at most one.
            const std::size_t size = share[k] / count + (b < share[k] % count ? 1 : 0);
            add_batch(candidates, begin, begin + size, workers[k].worker);
            begin += size;
        }
    }
}

std::vector<double> BatchScheduler::share_weights(const std::vector<WorkerSlot>& workers) const {
    std::vector<double> seconds(workers.size());  // per candidate and thread; 0: not measured
    // Speed per thread (candidates per second) of the workers that answered already: what a
    // worker that has not is assumed to deliver per thread.
    double measured_speed = 0;
    std::size_t measured_count = 0;
    double slowest = 0, fastest = 0;
    for (std::size_t k = 0; k < workers.size(); ++k) {
        seconds[k] = worker_thread_seconds_per_candidate(workers[k].worker);
        if (seconds[k] > 0) {
            const double per_thread = 1.0 / seconds[k];
            measured_speed += per_thread;
            ++measured_count;
            slowest = slowest == 0 ? per_thread : std::min(slowest, per_thread);
            fastest = std::max(fastest, per_thread);
        }
    }
    // Workers within kEqualSpeedRatio of each other share by threads: the measurements carry
    // the candidates' own spread of cost, and following it would add imbalance, not remove it.
    const bool by_speed = measured_count > 0 && fastest > kEqualSpeedRatio * slowest;
    const double mean_speed =
        measured_count > 0 ? measured_speed / static_cast<double>(measured_count) : 1.0;
    std::vector<double> weight(workers.size());
    for (std::size_t k = 0; k < workers.size(); ++k) {
        const double speed = !by_speed ? 1.0 : seconds[k] > 0 ? 1.0 / seconds[k] : mean_speed;
        weight[k] = static_cast<double>(threads_of(workers[k])) * speed;
    }
    return weight;
}

void BatchScheduler::begin_iteration(std::uint64_t iteration, std::uint64_t first_batch_id) {
    batches_.clear();
    answered_ = 0;
    iteration_ = iteration;
    next_batch_id_ = std::max(next_batch_id_, first_batch_id);
}

void BatchScheduler::add_batch(const std::vector<Candidate>& candidates, std::size_t begin,
                               std::size_t end, const std::string& intended_worker) {
    WorkBatch batch;
    batch.batch_id = next_batch_id_++;
    batch.iteration = iteration_;
    batch.intended_worker = intended_worker;
    batch.dimension = static_cast<std::uint32_t>(candidates[begin].x.size());
    batch.candidate_ids.reserve(end - begin);
    batch.values.reserve((end - begin) * batch.dimension);
    for (std::size_t i = begin; i < end; ++i) {
        batch.candidate_ids.push_back(candidates[i].id);
        batch.values.insert(batch.values.end(), candidates[i].x.begin(), candidates[i].x.end());
    }
    batches_.emplace(batch.batch_id, std::move(batch));
}

double BatchScheduler::worker_thread_seconds_per_candidate(const std::string& worker) const {
    const auto it = worker_thread_seconds_per_candidate_.find(worker);
    return it == worker_thread_seconds_per_candidate_.end() ? 0.0 : it->second;
}

double BatchScheduler::deadline_seconds(std::size_t candidates) const {
    return std::max(config_.min_deadline_seconds, config_.deadline_factor * seconds_per_candidate_ *
                                                      static_cast<double>(candidates));
}

const WorkBatch* BatchScheduler::dispatch(const std::string& worker, double now,
                                          DispatchPass pass) {
    const bool others_shares = pass != DispatchPass::kOwnShare;
    const bool own_overdue = pass == DispatchPass::kAnyOverdue;
    WorkBatch* chosen = nullptr;
    // Never-sent batches first, in id order: the worker's own, then anyone's, then another's.
    int chosen_rank = 3;
    for (auto& [id, batch] : batches_) {
        if (batch.answered || !batch.assigned_worker.empty())
            continue;
        const int rank = batch.intended_worker == worker ? 0
                         : batch.intended_worker.empty() ? 1
                                                         : 2;
        if (rank == 2 && !others_shares)
            continue;
        if (rank < chosen_rank) {
            chosen = &batch;
            chosen_rank = rank;
        }
        if (rank == 0)
            break;
    }
    // Then overdue batches, preferring those held by another worker (never-sent ones were
    // the loop above's to give).
    if (!chosen) {
        for (auto& [id, batch] : batches_) {
            if (batch.answered || batch.assigned_worker.empty() || batch.deadline > now ||
                (!own_overdue && batch.assigned_worker == worker))
                continue;
            if (!chosen || (chosen->assigned_worker == worker && batch.assigned_worker != worker)) {
                chosen = &batch;
            }
        }
        if (chosen)
            ++reissued_;
    }
    if (!chosen)
        return nullptr;
    chosen->overdue_holder =
        chosen->assigned_worker != worker ? chosen->assigned_worker : std::string();
    chosen->assigned_worker = worker;
    chosen->attempts += 1;
    chosen->deadline = now + deadline_seconds(chosen->candidate_ids.size());
    return chosen;
}

const WorkBatch* BatchScheduler::outstanding_batch() const {
    for (const auto& [id, batch] : batches_) {
        if (!batch.assigned_worker.empty() && !batch.answered)
            return &batch;
    }
    return nullptr;
}

bool BatchScheduler::record(std::uint64_t batch_id, const std::vector<std::uint64_t>& ids,
                            double evaluation_seconds, const std::string& worker,
                            std::size_t worker_threads) {
    auto it = batches_.find(batch_id);
    if (it == batches_.end() || it->second.answered)
        return false;
    WorkBatch& batch = it->second;
    if (ids.size() != batch.candidate_ids.size())
        return false;
    // Workers answer in the batch's order: sorted copies only for another order.
    if (ids != batch.candidate_ids) {
        std::vector<std::uint64_t> sorted_answer = ids, sorted_batch = batch.candidate_ids;
        std::sort(sorted_answer.begin(), sorted_answer.end());
        std::sort(sorted_batch.begin(), sorted_batch.end());
        if (sorted_answer != sorted_batch)
            return false;
    }
    batch.answered = true;
    ++answered_;
    if (evaluation_seconds > 0 && !ids.empty()) {
        // Exponential average of the measured per-candidate time (wall time of the batch on the
        // worker); it sets the deadlines.
        const double measured = evaluation_seconds / static_cast<double>(ids.size());
        seconds_per_candidate_ = 0.7 * seconds_per_candidate_ + 0.3 * measured;
        // Per worker and thread: it sizes the worker's share of the next iterations. The
        // pool spreads a batch over all its threads, so the batch's wall time covers
        // candidates / min(candidates, threads) candidates per thread. Floored so that a bogus
        // answer cannot make a worker infinitely fast.
        const std::string& answered_by = worker.empty() ? batch.assigned_worker : worker;
        if (!answered_by.empty()) {
            const double parallel = static_cast<double>(
                std::min<std::size_t>(ids.size(), std::max<std::size_t>(1, worker_threads)));
            const double per_thread = std::max(kMinSecondsPerCandidate, measured * parallel);
            const auto [entry, first] =
                worker_thread_seconds_per_candidate_.emplace(answered_by, per_thread);
            if (!first)
                entry->second =
                    (1 - kWorkerSpeedWeight) * entry->second + kWorkerSpeedWeight * per_thread;
        }
    }
    return true;
}

void BatchScheduler::release_worker(const std::string& worker) {
    for (auto& [id, batch] : batches_) {
        if (!batch.answered && batch.assigned_worker == worker)
            batch.deadline = 0;
    }
}

bool BatchScheduler::iteration_complete() const {
    return !batches_.empty() && answered_ == batches_.size();
}

std::size_t BatchScheduler::outstanding(const std::string& worker) const {
    std::size_t n = 0;
    for (const auto& [id, batch] : batches_) {
        if (!batch.answered && batch.assigned_worker == worker)
            ++n;
    }
    return n;
}

std::size_t BatchScheduler::undispatched() const {
    std::size_t n = 0;
    for (const auto& [id, batch] : batches_) {
        if (!batch.answered && batch.assigned_worker.empty())
            ++n;
    }
    return n;
}

}  // namespace trajswarm::coordinator
