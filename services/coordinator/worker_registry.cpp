#include "worker_registry.hpp"

#include <algorithm>

#include "trajswarm/core/error.hpp"

namespace trajswarm::coordinator {

WorkerRegistry::WorkerRegistry(double timeout_seconds, std::size_t batches_per_thread)
    : timeout_seconds_(timeout_seconds), batches_per_thread_(batches_per_thread) {
    if (!(timeout_seconds_ > 0.0)) {
        throw Error("worker registry: the heartbeat timeout must be positive");
    }
    if (batches_per_thread_ == 0) {
        throw Error("worker registry: batches per thread must be at least 1");
    }
}

bool WorkerRegistry::heartbeat(const std::string& worker_id, std::uint32_t threads,
                               const std::string& state, std::uint64_t heartbeat_seq,
                               double evaluations_per_second, double now) {
    if (state == "stopping") {
        if (workers_.erase(worker_id) != 0) {
            stopped_.push_back(worker_id);
        }
        return false;
    }
    auto [it, inserted] = workers_.try_emplace(worker_id);
    WorkerInfo& info = it->second;
    if (inserted) {
        info.joined_at = now;
    }
    info.threads = std::max<std::uint32_t>(1, threads);
    info.last_heartbeat = now;
    info.heartbeat_seq = heartbeat_seq;
    info.evaluations_per_second = evaluations_per_second;
    return inserted;
}

std::vector<std::string> WorkerRegistry::expire(double now) {
    std::vector<std::string> gone;
    gone.swap(stopped_);
    for (auto it = workers_.begin(); it != workers_.end();) {
        if (now - it->second.last_heartbeat > timeout_seconds_) {
            gone.push_back(it->first);
            it = workers_.erase(it);
        } else {
            ++it;
        }
    }
    return gone;
}

std::vector<std::string> WorkerRegistry::live() const {
    std::vector<std::string> ids;
    ids.reserve(workers_.size());
    for (const auto& [id, info] : workers_) {
        ids.push_back(id);
    }
    return ids;
}

std::size_t WorkerRegistry::capacity(const std::string& worker_id) const {
    const auto it = workers_.find(worker_id);
    return it == workers_.end() ? 0 : batches_per_thread_ * it->second.threads;
}

std::uint32_t WorkerRegistry::threads(const std::string& worker_id) const {
    const auto it = workers_.find(worker_id);
    return it == workers_.end() ? 0 : it->second.threads;
}

bool WorkerRegistry::mark_unresponsive(const std::string& worker_id) {
    const auto it = workers_.find(worker_id);
    if (it == workers_.end() || it->second.unresponsive)
        return false;
    it->second.unresponsive = true;
    return true;
}

bool WorkerRegistry::mark_responsive(const std::string& worker_id) {
    const auto it = workers_.find(worker_id);
    if (it == workers_.end() || !it->second.unresponsive)
        return false;
    it->second.unresponsive = false;
    return true;
}

bool WorkerRegistry::unresponsive(const std::string& worker_id) const {
    const auto it = workers_.find(worker_id);
    return it != workers_.end() && it->second.unresponsive;
}

bool WorkerRegistry::take_probe(const std::string& worker_id, double now, double interval) {
    const auto it = workers_.find(worker_id);
    if (it == workers_.end() || !it->second.unresponsive || now - it->second.last_probe < interval)
        return false;
    it->second.last_probe = now;
    return true;
}

double WorkerRegistry::joined_at(const std::string& worker_id) const {
    const auto it = workers_.find(worker_id);
    return it == workers_.end() ? 0.0 : it->second.joined_at;
}

std::uint32_t WorkerRegistry::total_threads() const {
    std::uint32_t total = 0;
    for (const auto& [id, info] : workers_) {
        total += info.threads;
    }
    return total;
}

}  // namespace trajswarm::coordinator
