#pragma once
// Splits one optimiser iteration into batches for workers, tracks which batch is where, re-issues
// batches whose deadline passed, and tells a first answer from a duplicate or a foreign one. The
// costs themselves are not kept here: the PlanSession holds an iteration's results. Pure logic:
// time is passed in, no transport, no threads.
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "trajswarm/optim/optimizer.hpp"

namespace trajswarm::coordinator {

struct SchedulerConfig {
    // Candidates per batch; 0 = automatic: the iteration in about batches_per_thread batches per
    // live worker thread (each message costs both sides DDS and thread wake-ups, so one per
    // thread when the share fits), within [1, max_batch_size].
    std::size_t batch_size = 16;
    double min_deadline_seconds = 2.0;  // never expect an answer sooner than this
    double deadline_factor = 4.0;       // deadline = factor x expected time (measured speed)
    double initial_seconds_per_candidate = 0.01;  // before any answer was measured
    std::size_t batches_per_thread = 1;           // automatic batch size (batch_size 0)
    std::size_t max_batch_size = 64;              // automatic batch size (batch_size 0)
};

// A live worker as start_iteration sees it: its share of an iteration follows its evaluation
// threads until it has answered, then its measured speed.
struct WorkerSlot {
    std::string worker;
    std::size_t threads = 1;
};

struct WorkBatch {
    std::uint64_t batch_id = 0;
    std::uint64_t iteration = 0;
    std::vector<std::uint64_t> candidate_ids;
    std::vector<double> values;  // row-major, candidate_ids.size() x dimension
    std::uint32_t dimension = 0;
    std::string intended_worker;  // sized for this worker's share (empty: for anyone)
    std::string assigned_worker;  // empty until dispatched
    std::string overdue_holder;   // set by dispatch(): who let it pass its deadline (re-issue)
    double deadline = 0;          // absolute time
    int attempts = 0;
    bool answered = false;  // record() accepted an answer
};

// The passes of a dispatch round, narrowest first: every worker takes its own share first, then
// may take another's unsent share (a worker that left or gets no batches now), and only at last a
// batch it let pass its deadline itself. Other workers' overdue batches are open in every pass.
enum class DispatchPass {
    kOwnShare,      // never-sent batches for this worker or for anyone; others' overdue batches
    kOthersShares,  // ... and never-sent batches intended for another worker
    kAnyOverdue,    // ... and the batches this worker itself let pass their deadline
};

class BatchScheduler {
  public:
    explicit BatchScheduler(SchedulerConfig config = {});

    // Starts an iteration from the optimiser's ask(); batch ids continue from `first_batch_id`
    // (monotonic across iterations and restarts, so a late answer is never confused).
    // `worker_threads` (live worker threads now) sizes the batches when batch_size is 0.
    void start_iteration(std::uint64_t iteration, const std::vector<Candidate>& candidates,
                         std::uint64_t first_batch_id, std::size_t worker_threads = 1);
    // The same, sized for these workers (with the automatic batch size). Each worker's share of
    // the candidates is proportional to its threads, or, once the measured speeds per thread
    // (worker_thread_seconds_per_candidate) differ by more than 5%, to threads x measured speed
    // (a worker not measured yet: the measured ones' mean); at least one candidate each while
    // there are as many candidates as workers; in batches_per_thread x threads batches (fewer
    // if the share is smaller, more if one would exceed max_batch_size) intended for it. Fixed
    // shares leave every iteration waiting for the slowest worker: on shared cores one worker
    // is often slower for hundreds of iterations. With a fixed batch_size, or no workers, this
    // is start_iteration(..., total threads).
    void start_iteration(std::uint64_t iteration, const std::vector<Candidate>& candidates,
                         std::uint64_t first_batch_id, const std::vector<WorkerSlot>& workers);
    // The batch size start_iteration uses for `candidates` and `worker_threads`.
    std::size_t batch_size_for(std::size_t candidates, std::size_t worker_threads) const;

    // The next batch to send to `worker` at time `now`, as far as `pass` allows (nullptr if
    // none): a never-sent batch (one intended for it first, then one for anyone, then, from
    // kOthersShares on, one intended for another worker), else one whose deadline passed
    // (preferably held by another worker; one `worker` itself let pass its deadline only in
    // kAnyOverdue).
    const WorkBatch* dispatch(const std::string& worker, double now,
                              DispatchPass pass = DispatchPass::kAnyOverdue);

    // Records an answer to `batch_id` for the candidates `ids` (in any order) from `worker`
    // (empty: the batch's holder), with `worker_threads` evaluation threads, whose evaluation
    // took `evaluation_seconds`. Returns false (and changes nothing) for an unknown batch, a
    // batch of another iteration, a duplicate, or ids that are not exactly the batch's: only a
    // first, matching answer may be told to the session.
    bool record(std::uint64_t batch_id, const std::vector<std::uint64_t>& ids,
                double evaluation_seconds, const std::string& worker = {},
                std::size_t worker_threads = 1);

    // Forgets the assignment of every batch held by `worker` (it left): they become due now.
    void release_worker(const std::string& worker);

    // An unanswered batch held by some worker (nullptr if none): a probe for a suspect worker
    // duplicates it, so the iteration never waits for the suspect.
    const WorkBatch* outstanding_batch() const;

    // Every batch of the iteration answered (the coordinator asks the PlanSession instead, which
    // holds the results).
    bool iteration_complete() const;
    bool idle() const { return batches_.empty(); }

    std::uint64_t next_batch_id() const { return next_batch_id_; }
    std::uint64_t iteration() const { return iteration_; }
    std::size_t outstanding(const std::string& worker) const;
    std::size_t undispatched() const;
    int reissued() const { return reissued_; }
    double seconds_per_candidate() const { return seconds_per_candidate_; }
    // Measured seconds per candidate for one of `worker`'s threads (batch wall time x the
    // threads the batch kept busy / its candidates, averaged); 0 before its first answer.
    double worker_thread_seconds_per_candidate(const std::string& worker) const;
    double deadline_seconds(std::size_t candidates) const;

  private:
    // Forgets the previous iteration's batches and answers.
    void begin_iteration(std::uint64_t iteration, std::uint64_t first_batch_id);
    // Each worker's weight in the split of an iteration (threads, or threads x measured speed).
    std::vector<double> share_weights(const std::vector<WorkerSlot>& workers) const;
    void add_batch(const std::vector<Candidate>& candidates, std::size_t begin, std::size_t end,
                   const std::string& intended_worker);

    SchedulerConfig config_;
    std::uint64_t iteration_ = 0;
    std::uint64_t next_batch_id_ = 0;
    std::map<std::uint64_t, WorkBatch> batches_;  // this iteration's batches by id
    std::size_t answered_ = 0;                    // batches answered
    double seconds_per_candidate_;
    std::map<std::string, double> worker_thread_seconds_per_candidate_;  // exponential averages
    int reissued_ = 0;
};

}  // namespace trajswarm::coordinator
