#pragma once
// The Monte-Carlo runner: every trial of an experiment, OpenMP over trials, rows streamed to
// the results file in trial order in blocks (memory does not grow with the trial count).
#include <atomic>
#include <chrono>
#include <vector>
#include <cstdint>
#include <string>

#include "vsrobust/results.hpp"
#include "vsrobust/sampling.hpp"

namespace vsrobust {

/// One trial with one controller: sample, check (47)-(49), simulate. A failed trial is a
/// status, never a throw.
TrialRow run_trial(const Experiment& e, const TrialSampler& sampler, std::int64_t k,
                   Trajectory* trajectory = nullptr, ControllerKind controller = ControllerKind::quaternion);

/// One closed loop of trial k at the given parameters (the body of run_trial).
TrialRow simulate_trial(const Experiment& e, const TrialParams& p, std::int64_t k, ControllerKind controller,
                        Trajectory* trajectory);

/// A row with trial k's parameters and conditions (47)-(49) filled in, without simulating.
TrialRow condition_row(const Experiment& e, const TrialParams& p);

struct RunOptions {
  std::string output;
  int threads = 0;            // 0: OpenMP's default
  bool resume = false;
  bool force = false;
  bool progress = true;       // a progress bar on stderr (only when it is a terminal)
  std::int64_t block = 1024;  // trials per committed block (one HDF5 chunk; ~30 ms of writing each)
};

struct RunOutcome {
  std::int64_t trials = 0;    // trials committed in the file at the end
  bool interrupted = false;   // SIGINT / SIGTERM: the file is consistent, complete = 0
  bool stopped_early = false; // the stop rule (stop.ci_half_width) was met
  double seconds = 0;
};

/// Set by the CLI's signal handler; the runner stops at the next block boundary.
extern std::atomic<bool> g_stop_requested;

/// Validate the experiment's initial poses (the first trials must be visible within
/// max_redraws), then run the sweep into options.output.
RunOutcome run_sweep(const Experiment& e, const std::string& config_json, const RunOptions& options);

/// Fails with a ConfigError when the first trials' initial poses cannot be made visible.
void check_initial_poses(const Experiment& e, const TrialSampler& sampler);

// The pieces of a sweep, shared by the single-process and the MPI runner.

/// Rows of the block starting at `first`: blocks end on multiples of `block` (one HDF5 chunk
/// each, see results.hpp), also after a resume from any row.
std::int64_t block_length(std::int64_t first, std::int64_t block, std::int64_t total);
/// Run trials [first, first + n) with every controller of the experiment (n x controllers
/// rows, trial-major) with OpenMP; trajectories for the trials below record.trajectories.
void compute_block(const Experiment& e, const TrialSampler& sampler, std::int64_t first, std::int64_t n,
                   std::vector<TrialRow>& rows, std::vector<Trajectory>& trajectories);
/// Create the results file, or continue it with --resume (chunks of block x controllers rows).
ResultsWriter open_results(const Experiment& e, const TrialSampler& sampler, const std::string& config_json,
                           const RunOptions& opt);
/// Trials whose rows (all controllers) are committed.
std::int64_t trials_committed(const ResultsWriter& w, const Experiment& e);
/// /trajectories/<trial> for the first controller, /trajectories/<trial>_<controller> for others.
std::string trajectory_name(std::int64_t trial, ControllerKind c, bool first_controller);
/// Write a block's trajectories, then its rows (committed).
void commit_block(ResultsWriter& w, const Experiment& e, std::int64_t first, const std::vector<TrialRow>& rows,
                  const std::vector<Trajectory>& trajectories);

/// The adaptive stop rule: the 95% Wilson half-width of the first controller's rate over the
/// committed trials, checked at block boundaries.
class AdaptiveStop {
 public:
  explicit AdaptiveStop(const Experiment& e) : half_width_(e.stop_ci_half_width), nc_(e.controllers.size()) {}
  bool enabled() const { return half_width_ > 0; }
  /// Count a committed block's rows; true once the rule is met.
  bool add(const std::vector<TrialRow>& rows);
  /// Count the rows already in a file being resumed.
  void add_committed(const std::string& results_path);
  double half_width() const;

 private:
  double half_width_;
  std::size_t nc_;
  std::int64_t n_ = 0, converged_ = 0;
};

/// A progress bar with rate and ETA on stderr, only when stderr is a terminal.
class Progress {
 public:
  Progress(std::int64_t done, std::int64_t total, bool enabled);
  void update(std::int64_t done);
  void finish();

 private:
  std::int64_t start_done_, total_;
  bool enabled_;
  std::chrono::steady_clock::time_point t0_;
};

}  // namespace vsrobust
