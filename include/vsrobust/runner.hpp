#pragma once
// The Monte-Carlo runner: every trial of an experiment, OpenMP over trials, rows streamed to
// the results file in trial order in blocks (memory does not grow with the trial count).
#include <atomic>
#include <cstdint>
#include <string>

#include "vsrobust/results.hpp"
#include "vsrobust/sampling.hpp"

namespace vsrobust {

/// One trial: sample, check (47)-(49), simulate. A failed trial is a status, never a throw.
TrialRow run_trial(const Experiment& e, const TrialSampler& sampler, std::int64_t k,
                   Trajectory* trajectory = nullptr);

/// A row with trial k's parameters and conditions (47)-(49) filled in, without simulating.
TrialRow condition_row(const Experiment& e, const TrialParams& p);

struct RunOptions {
  std::string output;
  int threads = 0;            // 0: OpenMP's default
  bool resume = false;
  bool force = false;
  bool progress = true;       // a progress bar on stderr (only when it is a terminal)
  std::int64_t block = 256;   // rows per committed block
};

struct RunOutcome {
  std::int64_t trials = 0;    // rows committed in the file at the end
  bool interrupted = false;   // SIGINT / SIGTERM: the file is consistent, complete = 0
  double seconds = 0;
};

/// Set by the CLI's signal handler; the runner stops at the next block boundary.
extern std::atomic<bool> g_stop_requested;

/// Validate the experiment's initial poses (the first trials must be visible within
/// max_redraws), then run the sweep into options.output.
RunOutcome run_sweep(const Experiment& e, const std::string& config_json, const RunOptions& options);

/// Fails with a ConfigError when the first trials' initial poses cannot be made visible.
void check_initial_poses(const Experiment& e, const TrialSampler& sampler);

}  // namespace vsrobust
