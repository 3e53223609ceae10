#pragma once
// The Monte-Carlo sweep: every trial of an experiment, OpenMP over trials, rows streamed to
// the results file in trial order in blocks (memory does not grow with the trial count).
//
// SweepCore is what the single-process driver (run_sweep, here) and the MPI driver
// (mpi_sweep.hpp) share: the set-up (the results file, created or resumed), block assembly,
// the commit of a block (trajectories, then rows), the adaptive stop rule, progress, and the
// completion rule. A driver only decides who computes which block.
#include <atomic>
#include <cstdint>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "vsrobust/results.hpp"
#include "vsrobust/trial.hpp"

namespace vsrobust {

struct RunOptions {
  std::string output;
  int threads = 0;  // 0: OpenMP's default
  bool resume = false;
  bool force = false;
  std::int64_t block = 1024;  // trials per committed block (one HDF5 chunk; ~30 ms of writing each)
  /// Called once before the first block and after each committed block with (trials
  /// committed, trials in the sweep).
  std::function<void(std::int64_t, std::int64_t)> progress;
  /// When set and true, the sweep stops at the next block boundary (the file stays
  /// consistent and resumable, complete = 0).
  const std::atomic<bool>* stop = nullptr;
  /// When set and true, the sweep stops after the trials in flight: the trials of the block
  /// finished before them are committed (a partial block; --resume continues from there).
  const std::atomic<bool>* stop_now = nullptr;
  /// Bytes the sweep may take (0: the machine's: its physical memory, or the address-space
  /// limit if lower; the free space of the output's file system). Checked before any work.
  std::int64_t max_memory = 0, max_disk = 0;
};

/// What a sweep will take, from the experiment alone (computed before any work): the memory of
/// the trajectories of one block (the block's recorded trials are held until it is written)
/// and the disk of the rows (uncompressed: gzip only makes it less) and of every trajectory.
struct SweepFootprint {
  std::int64_t trajectory_rows = 0;  // rows of one recorded trajectory
  std::int64_t trajectories = 0;     // recorded in the sweep (trials x controllers)
  std::int64_t held = 0;             // recorded trajectories held at once (one block's)
  double memory = 0, disk = 0;       // bytes
};
SweepFootprint sweep_footprint(const Experiment& e, std::int64_t block);
/// The limits that apply to a sweep of these options (options.max_* or the machine's).
std::pair<double, double> footprint_limits(const RunOptions& options);
/// ConfigError "/record: the sweep's trajectories take about 600.0 GB of memory (...), more
/// than the 3.1 GB allowed (...)" above a limit; the warnings above half of one.
std::vector<std::string> check_footprint(const Experiment& e, const RunOptions& options);
/// The same for one trial recorded every `every` control periods (simulate -o, the Python
/// module's simulate): its one trajectory held, and written to `output` ("" : none) with the
/// machine's limits.
std::vector<std::string> check_trial_footprint(const Experiment& e, int every,
                                               const std::string& output);
/// "1.5 GB" (decimal units).
std::string byte_text(double bytes);

/// The ranges of RunOptions (the CLI's --threads and --block): threads 0 (OpenMP's default) to
/// kMaxThreads, block 1 to kMaxBlock.
constexpr int kMaxThreads = 4096;
constexpr std::int64_t kMaxBlock = std::int64_t{1} << 20;
/// ConfigError "block = 0: must be >= 1 and <= 1048576" for options outside their ranges; every
/// sweep runs it before any work (the Python module's run() included).
void check_run_options(const RunOptions& options);

struct RunOutcome {
  std::int64_t trials = 0;     // trials committed in the file at the end
  bool interrupted = false;    // stopped on request before the last trial: complete = 0
  bool stopped_early = false;  // the stop rule (stop.ci_half_width) was met
  double seconds = 0;
};

/// What a sweep's rows depend on besides the experiment file: the sampling scheme
/// (kSamplingScheme) and the name@version of each control law the experiment runs, as
/// compact JSON, e.g. {"control_laws":["quaternion@1"],"sampling_scheme":1}. Written as the
/// results' `provenance` attribute and hashed into config_hash with the config.
std::string sweep_provenance(const Experiment& e);

/// What the sweep writes (rows, trajectory groups and their names' lengths), for sizing the
/// results file's index structures once (results.hpp, ResultsExtent).
ResultsExtent sweep_extent(const Experiment& e, const TrialSampler& sampler);

/// Rows of the block starting at `first`: blocks end on multiples of `block` (one HDF5 chunk
/// each, see results.hpp), also after a resume from any row.
std::int64_t block_length(std::int64_t first, std::int64_t block, std::int64_t total);

/// Run trials [first, first + n) with every controller of the experiment (n x controllers
/// rows, trial-major) with OpenMP; trajectories for the trials below record.trajectories.
/// With `stop_now` set and true no further trial is started; the trials finished before the
/// first one not run are kept (rows and trajectories cut there) and their number returned
/// (n when not stopped).
std::int64_t compute_block(const Experiment& e, const TrialSampler& sampler, std::int64_t first,
                           std::int64_t n, std::vector<TrialRow>& rows,
                           std::vector<Trajectory>& trajectories,
                           const std::atomic<bool>* stop_now = nullptr);

/// /trajectories/<trial> for the first controller, /trajectories/<trial>_<controller> for others.
std::string trajectory_name(std::int64_t trial, ControllerKind c, bool first_controller);

/// The adaptive stop rule: the 95% Wilson half-width of the first controller's rate over the
/// committed trials, checked at block boundaries.
class AdaptiveStop {
 public:
  explicit AdaptiveStop(const Experiment& e)
      : half_width_(e.stop.ci_half_width), nc_(e.controllers.size()) {}
  bool enabled() const { return half_width_ > 0; }
  /// Count a committed block's rows; true once the rule is met.
  bool add(const std::vector<TrialRow>& rows);
  /// Count the rows already in a file being resumed.
  void add_committed(const ResultsReader& r);
  double half_width() const;

 private:
  double half_width_;
  std::size_t nc_;
  std::int64_t n_ = 0, converged_ = 0;
};

/// The part of a sweep that does not depend on who computes the blocks.
class SweepCore {
 public:
  /// Opens the results file (created, or continued with options.resume) for the experiment,
  /// its config the experiment's canonical text (to_json(e).dump(), what config_hash hashes).
  SweepCore(const Experiment& e, const RunOptions& options);
  const Experiment& experiment() const { return e_; }
  const TrialSampler& sampler() const { return sampler_; }
  std::int64_t total() const { return total_; }
  /// Trials whose rows (all controllers) are committed.
  std::int64_t committed() const;
  /// The commit blocks still to run, as (first, n), in trial order.
  std::vector<std::pair<std::int64_t, std::int64_t>> remaining_blocks() const;
  /// Commit one whole block (trajectories, then rows), report progress, apply the stop rule.
  /// Returns true once the stop rule is met (nothing more may be committed).
  bool commit(std::int64_t first, const std::vector<TrialRow>& rows,
              const std::vector<Trajectory>& trajectories);
  bool stop_requested() const { return options_.stop && options_.stop->load(); }
  /// The completion rule: complete when every trial is committed or the stop rule was met.
  RunOutcome finish();

 private:
  const Experiment& e_;
  TrialSampler sampler_;
  RunOptions options_;
  ResultsWriter writer_;
  AdaptiveStop rule_;
  std::int64_t total_ = 0;
  bool stopped_early_ = false;
  double t0_ = 0;
};

/// Run the sweep into options.output in this process.
RunOutcome run_sweep(const Experiment& e, const RunOptions& options);

}  // namespace vsrobust
