#include "progress.hpp"

#include <unistd.h>

#include <algorithm>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <string>

namespace vsrobust::cli {

std::atomic<bool> g_stop_requested{false};

namespace {
// The message of a second signal, made before any signal can come (a handler may only write).
char g_again[512] = "vsrobust: interrupted again: stopped now\n";
std::size_t g_again_length = std::strlen(g_again);

void on_signal(int) {
  // The first signal: stop at the next block boundary (the sweep commits what it has). The
  // second: stop now. The file is then what a kill at this moment leaves, whose committed
  // rows are intact (docs/results.md, "Crash consistency").
  if (g_stop_requested.exchange(true)) {
    [[maybe_unused]] const ssize_t n = ::write(STDERR_FILENO, g_again, g_again_length);
    ::_exit(130);
  }
}
}  // namespace

void install_stop_handlers(const std::string& output) {
  if (!output.empty()) {
    const std::string m =
        "vsrobust: interrupted again: stopped now, without finishing the block; "
        "the rows committed to " +
        output + ", if any, are intact (continue with --resume)\n";
    g_again_length = std::min(m.size(), sizeof g_again - 1);
    std::memcpy(g_again, m.data(), g_again_length);
  }
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
}

ProgressBar::ProgressBar(bool enabled)
    : enabled_(enabled && isatty(STDERR_FILENO)), t0_(std::chrono::steady_clock::now()) {}

void ProgressBar::update(std::int64_t done, std::int64_t total) {
  if (!enabled_) return;
  if (start_done_ < 0)
    start_done_ = done;  // the first report (before any block): rates count from it
  const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
  const double rate = el > 0 ? static_cast<double>(done - start_done_) / el : 0;
  const double eta = rate > 0 ? static_cast<double>(total - done) / rate : 0;
  const int width = 30;
  const int fill = total > 0 ? static_cast<int>(width * done / total) : width;
  std::fprintf(stderr, "\r[%-*s] %lld/%lld  %.0f trials/s  ETA %.0f s ", width,
               std::string(static_cast<std::size_t>(fill), '#').c_str(),
               static_cast<long long>(done), static_cast<long long>(total), rate, eta);
  std::fflush(stderr);
}

void ProgressBar::finish() {
  if (enabled_) std::fprintf(stderr, "\n");
}

}  // namespace vsrobust::cli
