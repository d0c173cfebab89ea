#pragma once
// Campaign runs over MPI ranks: `mpirun -np N calbench calibrate CAMPAIGN`. Rank 0 is the
// master: it alone opens the campaign folder's lock and SQLite database, and it runs no simulation.
// Ranks 1..N-1 are workers: each asks for a run, gets one (dynamic load balancing: runs differ in
// cost, so a fixed split would leave ranks idle), evaluates it with the lab-test evaluator the
// serial runner uses (bench/campaign/lab_evaluator.hpp: the same child `calbench run TEST --json
// --out DIR/runs/run_NNNN ...`, with the campaign's --threads; a crash of a simulation ends that
// run, not the worker) and sends the evaluation back. On rank 0 the workers are one more
// calibration::Evaluator, whose batch hands out the points, under the serial runner's own
// run_pending (bench/campaign/runner.hpp): the same database bookkeeping, resume and stop on a
// rejected input. A run's seed is in its row, so the database is the same for any number of ranks.
//
// The run folders are written by the workers, at the path rank 0 gives (its absolute campaign
// folder): on a cluster the campaign folder must be on a file system every node sees (home or
// project space, not node-local /tmp). The database is still touched by rank 0 only, so SQLite
// never runs on a network file system from two nodes.
//
// A dead worker: Open MPI (4.1, Debian 12) ends the whole job when a rank dies. Rows the job left
// `running` (that worker's run, and the other workers' runs in flight) go back to `pending` on the
// next start, as after a killed serial runner; done rows are never run again. (Do not start the job
// with `mpirun --enable-recovery`: without ULFM, MPI cannot tell rank 0 that a worker died, and it
// would wait for that worker's run for ever.)
//
// Messages (MPI_BYTE, CBOR): worker -> 0 `ready` once at start, then a `result` (the evaluation)
// after each run; 0 -> worker `work` {job, settings (the lab-test evaluator's), point} or `stop`. Ranks wait by polling with short
// sleeps, not in a blocking receive: Open MPI's blocking calls spin a core, and rank 0 shares its
// node with the workers' simulations.
#include <filesystem>
#include <optional>
#include <vector>

#include "bench/campaign/runner.hpp"

namespace calbench::campaign::mpi {

/// This process's rank in a job started by an MPI launcher (mpirun / mpiexec of Open MPI or MPICH,
/// Slurm's srun), read from the launcher's environment before MPI is initialised; none otherwise.
std::optional<int> launcher_rank();

/// True if this program was built with MPI (CMake option CALBENCH_WITH_MPI).
bool available();

#ifdef CALBENCH_HAVE_MPI

/// MPI_Init on construction, MPI_Finalize on destruction.
class Session {
 public:
  Session();
  ~Session();
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;
  int rank() const { return rank_; }
  int size() const { return size_; }
  /// Ends every rank of the job at once (MPI_Abort): for an error while workers are busy.
  [[noreturn]] void abort(int code) const;

 private:
  int rank_ = 0, size_ = 1;
};

/// Rank 0's side: a PendingRunner (bench/campaign/distributed.hpp) that hands the pending runs to
/// the workers (through the evaluator Pool), and the stop at the end.
class Master {
 public:
  explicit Master(const Session& session);
  /// Every pending run of the folder (any kind), one per worker at a time, until none is left;
  /// `options.jobs` is ignored (one run per worker). Resets rows left running and, with
  /// options.retry_failed, failed rows, as run_pending does; stops on a rejected input as it does.
  RunnerReport run_pending(CampaignFolder& folder, const RunnerOptions& options);
  /// Tells every worker to end (after its `ready`); idempotent. Call it on success and on an error
  /// while no worker is busy; with a worker busy the job has to be aborted (Session::abort).
  void stop_workers();
  int busy() const;
  int workers() const { return size_ - 1; }
  /// Runs finished by each rank (index = rank; rank 0 runs none), over this process's sessions.
  const std::vector<int>& runs_per_rank() const { return runs_per_rank_; }

 private:
  class Pool;  ///< the workers as a calibration::Evaluator
  int size_;
  std::vector<bool> ready_, stopped_;
  std::vector<std::size_t> busy_with_;  ///< 1 + the batch index of its point per rank, 0: idle
  std::vector<int> runs_per_rank_;
};

/// A worker rank's life: ready, then runs until rank 0 says stop.
void worker(const Session& session);

#endif

}  // namespace calbench::campaign::mpi
