#pragma once
// The workers the coordinator may send batches to, from their WorkerStatus heartbeats. A worker
// is alive while heartbeats keep arriving within the timeout and it does not say it is stopping;
// DDS liveliness reports far later, so this is the application-level rule. Time is passed in.
#include <cstddef>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace trajswarm::coordinator {

struct WorkerInfo {
    std::uint32_t threads = 1;
    double joined_at = 0.0;       // time of its first heartbeat
    double last_heartbeat = 0.0;  // time of the last heartbeat received
    std::uint64_t heartbeat_seq = 0;
    double evaluations_per_second = 0.0;  // as the worker reports it
    // Let a batch pass its deadline: it may not receive what the coordinator writes (e.g. its
    // readers never matched), so it gets only probes until it answers something.
    bool unresponsive = false;
    double last_probe = -1e300;
};

class WorkerRegistry {
  public:
    // A worker is dropped `timeout_seconds` after its last heartbeat; it may hold
    // batches_per_thread x threads batches at once.
    WorkerRegistry(double timeout_seconds, std::size_t batches_per_thread);

    // Records a heartbeat. A worker whose state is "stopping" is removed instead. Returns true if
    // this is a worker not known before.
    bool heartbeat(const std::string& worker_id, std::uint32_t threads, const std::string& state,
                   std::uint64_t heartbeat_seq, double evaluations_per_second, double now);

    // Removes and returns the workers silent for longer than the timeout, and those that said
    // they are stopping since the last call.
    std::vector<std::string> expire(double now);

    bool alive(const std::string& worker_id) const { return workers_.count(worker_id) != 0; }
    // Live worker ids in id order.
    std::vector<std::string> live() const;
    std::size_t size() const { return workers_.size(); }
    // Batches the worker may hold at once (at least 1).
    std::size_t capacity(const std::string& worker_id) const;
    std::uint32_t total_threads() const;
    // The worker's evaluation threads (0 if unknown).
    std::uint32_t threads(const std::string& worker_id) const;
    // When the worker's first heartbeat arrived (0 if unknown).
    double joined_at(const std::string& worker_id) const;

    // A batch held by the worker passed its deadline: returns true if it was responsive so far.
    bool mark_unresponsive(const std::string& worker_id);
    // The worker answered a batch: returns true if it was unresponsive.
    bool mark_responsive(const std::string& worker_id);
    bool unresponsive(const std::string& worker_id) const;
    // True (and the probe recorded) if an unresponsive worker's last probe is `interval` old.
    bool take_probe(const std::string& worker_id, double now, double interval);

  private:
    double timeout_seconds_;
    std::size_t batches_per_thread_;
    std::map<std::string, WorkerInfo> workers_;
    std::vector<std::string> stopped_;  // said "stopping", not yet returned by expire()
};

}  // namespace trajswarm::coordinator
