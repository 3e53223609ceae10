#pragma once
// Sweeps across MPI ranks (OpenMP inside each): rank 0 writes the one results file in trial
// order and computes blocks itself between serving the others; blocks go out dynamically,
// two in flight per worker, so a slow rank holds no one back. Rows are bitwise identical to
// the single-process run: a trial's result depends on (seed, index, config) alone.
//
// The same interface exists in a build without MPI (an inactive session of one rank), so
// callers need no #ifdef.
#include <string>

#include "vsrobust/sweep.hpp"

namespace vsrobust {

/// Whether this build has the MPI runner.
bool mpi_available();

/// Initialises MPI only when the process was started by mpirun/srun (so a serial run never
/// touches MPI), and finalises it. Without MPI (or not launched by mpirun): one rank.
class MpiSession {
 public:
  MpiSession(int& argc, char**& argv);
  ~MpiSession();
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;
  int rank() const { return rank_; }
  int size() const { return size_; }
  /// Whether MPI was initialised (the process was started by mpirun).
  bool active() const { return active_; }
  /// End every rank's process with this exit code (a failing rank ends the job).
  [[noreturn]] void abort(int code) const;

 private:
  bool active_ = false;
  int rank_ = 0, size_ = 1;
};

/// Run the sweep on all ranks; every rank calls it. Rank 0's outcome is the job's. With one
/// rank this is run_sweep.
RunOutcome run_sweep_mpi(const Experiment& e, const RunOptions& options, const MpiSession& mpi);

}  // namespace vsrobust
