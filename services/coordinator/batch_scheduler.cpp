#include "batch_scheduler.hpp"

#include <algorithm>

#include "trajswarm/error.hpp"

namespace trajswarm::coordinator {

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
    batches_.clear();
    costs_.clear();
    batch_answered_.clear();
    iteration_ = iteration;
    next_batch_id_ = std::max(next_batch_id_, first_batch_id);
    expected_ = candidates.size();
    for (std::size_t start = 0; start < candidates.size(); start += batch_size) {
        WorkBatch batch;
        batch.batch_id = next_batch_id_++;
        batch.iteration = iteration;
        const std::size_t end = std::min(candidates.size(), start + batch_size);
        batch.dimension = static_cast<std::uint32_t>(candidates[start].x.size());
        for (std::size_t i = start; i < end; ++i) {
            batch.candidate_ids.push_back(candidates[i].id);
            batch.values.insert(batch.values.end(), candidates[i].x.begin(), candidates[i].x.end());
        }
        batch_answered_[batch.batch_id] = false;
        batches_.emplace(batch.batch_id, std::move(batch));
    }
}

double BatchScheduler::deadline_seconds(std::size_t candidates) const {
    return std::max(config_.min_deadline_seconds, config_.deadline_factor * seconds_per_candidate_ *
                                                      static_cast<double>(candidates));
}

const WorkBatch* BatchScheduler::dispatch(const std::string& worker, double now, bool own_overdue) {
    WorkBatch* chosen = nullptr;
    // Never-sent batches first, in id order.
    for (auto& [id, batch] : batches_) {
        if (!batch_answered_[id] && batch.assigned_worker.empty()) {
            chosen = &batch;
            break;
        }
    }
    // Then overdue batches, preferring those held by another worker.
    if (!chosen) {
        for (auto& [id, batch] : batches_) {
            if (batch_answered_[id] || batch.deadline > now ||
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
        const auto answered = batch_answered_.find(id);
        if (!batch.assigned_worker.empty() && answered != batch_answered_.end() &&
            !answered->second)
            return &batch;
    }
    return nullptr;
}

bool BatchScheduler::record(std::uint64_t batch_id, const std::vector<std::uint64_t>& ids,
                            const std::vector<double>& costs, double evaluation_seconds) {
    auto it = batches_.find(batch_id);
    if (it == batches_.end() || batch_answered_[batch_id])
        return false;
    const WorkBatch& batch = it->second;
    if (ids.size() != costs.size() || ids.size() != batch.candidate_ids.size())
        return false;
    std::vector<std::uint64_t> sorted_answer = ids, sorted_batch = batch.candidate_ids;
    std::sort(sorted_answer.begin(), sorted_answer.end());
    std::sort(sorted_batch.begin(), sorted_batch.end());
    if (sorted_answer != sorted_batch)
        return false;
    for (std::size_t i = 0; i < ids.size(); ++i)
        costs_[ids[i]] = costs[i];
    batch_answered_[batch_id] = true;
    if (evaluation_seconds > 0 && !ids.empty()) {
        // Exponential average of the measured per-candidate time (wall time of the batch on the
        // worker); it sets the deadlines.
        const double measured = evaluation_seconds / static_cast<double>(ids.size());
        seconds_per_candidate_ = 0.7 * seconds_per_candidate_ + 0.3 * measured;
    }
    return true;
}

void BatchScheduler::release_worker(const std::string& worker) {
    for (auto& [id, batch] : batches_) {
        if (!batch_answered_[id] && batch.assigned_worker == worker)
            batch.deadline = 0;
    }
}

bool BatchScheduler::iteration_complete() const {
    return !batches_.empty() && costs_.size() == expected_;
}

void BatchScheduler::results(std::vector<std::uint64_t>& ids, std::vector<double>& costs) const {
    ids.clear();
    costs.clear();
    for (const auto& [id, cost] : costs_) {  // std::map: candidate-id order
        ids.push_back(id);
        costs.push_back(cost);
    }
}

std::size_t BatchScheduler::outstanding(const std::string& worker) const {
    std::size_t n = 0;
    for (const auto& [id, batch] : batches_) {
        if (!batch_answered_.at(id) && batch.assigned_worker == worker)
            ++n;
    }
    return n;
}

std::size_t BatchScheduler::undispatched() const {
    std::size_t n = 0;
    for (const auto& [id, batch] : batches_) {
        if (!batch_answered_.at(id) && batch.assigned_worker.empty())
            ++n;
    }
    return n;
}

}  // namespace trajswarm::coordinator
