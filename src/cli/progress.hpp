#pragma once
// A progress bar with rate and ETA on stderr (only when stderr is a terminal), and the
// SIGINT/SIGTERM handler that asks a running sweep to stop at its next block boundary.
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

/// Set by SIGINT / SIGTERM once install_stop_handlers() was called. A second signal exits at
/// once (130), saying that the rows committed to `output` are intact.
extern std::atomic<bool> g_stop_requested;
void install_stop_handlers(const std::string& output = {});

}  // namespace vsrobust::cli
