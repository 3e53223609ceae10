#include "progress.hpp"

#include <unistd.h>

#include <algorithm>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <string>

namespace vsrobust::cli {

std::atomic<bool> g_stop_requested{false};
std::atomic<bool> g_stop_now{false};

namespace {
// The messages of a second and a third signal, made before any signal can come (a handler may
// only write).
char g_second[512] = "vsrobust: interrupted again: stopping after the trials in flight\n";
std::size_t g_second_length = std::strlen(g_second);
char g_third[512] = "vsrobust: interrupted a third time: stopped now\n";
std::size_t g_third_length = std::strlen(g_third);
std::atomic<int> g_signals{0};
static_assert(std::atomic<int>::is_always_lock_free && std::atomic<bool>::is_always_lock_free,
              "the handler's atomics must be lock-free to be async-signal-safe");

void on_signal(int) {
  // The first signal: stop at the next block boundary (the sweep commits what it has). The
  // second: stop after the trials in flight and commit those of the block that are done. The
  // third: stop now; the file is then what a kill at this moment leaves, whose committed rows
  // are intact (docs/results.md, "Crash consistency").
  const int n = g_signals.fetch_add(1) + 1;
  if (n == 1) {
    g_stop_requested = true;
  } else if (n == 2) {
    g_stop_now = true;
    [[maybe_unused]] const ssize_t w = ::write(STDERR_FILENO, g_second, g_second_length);
  } else {
    [[maybe_unused]] const ssize_t w = ::write(STDERR_FILENO, g_third, g_third_length);
    ::_exit(130);
  }
}

void set_message(char* buffer, std::size_t capacity, std::size_t& length, const std::string& m) {
  length = std::min(m.size(), capacity - 1);
  std::memcpy(buffer, m.data(), length);
}
}  // namespace

void install_stop_handlers(const std::string& output) {
  if (!output.empty()) {
    set_message(g_second, sizeof g_second, g_second_length,
                "vsrobust: interrupted again: stopping after the trials in flight; those of the "
                "block that are done are committed to " +
                    output + " (a third signal stops at once)\n");
    set_message(g_third, sizeof g_third, g_third_length,
                "vsrobust: interrupted a third time: stopped now, without finishing the trials "
                "in flight; the rows committed to " +
                    output + ", if any, are intact (continue with --resume)\n");
  }
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  // mpirun forwards SIGUSR1 to every rank but answers SIGINT and SIGTERM itself, with exit 1
  // (docs/mpi.md, "Interrupting"): SIGUSR1 is a stop request too.
  std::signal(SIGUSR1, on_signal);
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
