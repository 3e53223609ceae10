#pragma once
// A progress bar with rate and ETA on stderr (only when stderr is a terminal), and the
// SIGINT/SIGTERM handler that asks a running sweep to stop at its next block boundary
// (a second signal: after the trials in flight).
#include <atomic>
#include <string>
#include <chrono>
#include <cstdint>

namespace vsrobust::cli {

class ProgressBar {
 public:
  explicit ProgressBar(bool enabled);
  void update(std::int64_t done, std::int64_t total);
  void finish();

 private:
  bool enabled_;
  std::int64_t start_done_ = -1;
  std::chrono::steady_clock::time_point t0_;
};

/// Set by SIGINT / SIGTERM once install_stop_handlers() was called: the first signal sets
/// g_stop_requested (stop at the next block boundary), the second g_stop_now (stop after the
/// trials in flight, committing the block's trials that are done), and a third exits at once
/// (130), saying that the rows committed to `output` are intact.
extern std::atomic<bool> g_stop_requested;
extern std::atomic<bool> g_stop_now;
void install_stop_handlers(const std::string& output = {});

}  // namespace vsrobust::cli
