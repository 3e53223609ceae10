#include "simulate_lanes.hpp"

#include <array>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "lanes_pack.hpp"
#ifdef VSROBUST_LANES_AVX2
#include "lanes_avx2.hpp"
#endif

namespace vsrobust::detail {

namespace {

bool have_avx2() {
#ifdef VSROBUST_LANES_AVX2
  __builtin_cpu_init();
  return __builtin_cpu_supports("avx2");
#else
  return false;
#endif
}

int lanes_from_environment() {
  const char* v = std::getenv("VSROBUST_LANES");
  const std::string s = v ? v : "auto";
  if (s == "off" || s == "0" || s == "1") return 0;
  if (s == "2") return 2;
  return have_avx2() ? 4 : 2;
}

// The trials jobs[0..n) of the arrays, K at a time: observe every lane, the bookkeeping of each
// lane's run (RunRecorder, on the lane's state read into a LoopState), advance every lane; a
// lane whose run ended takes the next trial after the advance.
template <int K, class Observe, class Advance>
void run_in_lanes(const LoopSetup* const* setups, const RelativePose* poses, RunResult* results,
                  const std::vector<std::size_t>& jobs, const StepLanesSetup& S, Observe observe_fn,
                  Advance advance_fn) {
  auto lanes = std::make_unique<StepLanes<K>>();
  std::vector<LoopState> view(K);  // (a LoopState carries its frame ring: on the heap)
  std::array<std::optional<RunRecorder>, K> run;
  std::array<std::size_t, K> job{};
  std::size_t next = 0;
  auto start = [&](int l, std::size_t j) {
    const LoopSetup& L = *setups[j];
    lanes_pack::put_trial(*lanes, l, L, initial_state(L, poses[j]));
  };
  auto fill = [&](int l) {
    if (next < jobs.size()) {
      job[l] = jobs[next++];
      start(l, job[l]);
      run[l].emplace(*setups[job[l]]);
    } else {  // no trial left: the lane steps a fresh copy of the first, and is not read
      start(l, jobs[0]);
    }
  };
  for (int l = 0; l < K; ++l) fill(l);
  for (;;) {
    bool any = false;
    for (int l = 0; l < K; ++l) any = any || run[l].has_value();
    if (!any) break;
    int stop[K];
    observe_fn(S, *lanes, stop);
    bool ended[K] = {};
    for (int l = 0; l < K; ++l) {
      if (!run[l]) continue;
      lanes_pack::read_state(*lanes, l, view[l]);
      const std::optional<Status> st =
          stop[l] >= 0 ? std::optional<Status>(static_cast<Status>(stop[l])) : std::nullopt;
      if (!run[l]->after_observe(view[l], st)) {
        results[job[l]] = run[l]->finish(view[l]);
        run[l].reset();
        ended[l] = true;
      }
    }
    advance_fn(*lanes, S.dt);
    for (int l = 0; l < K; ++l)
      if (ended[l]) fill(l);
  }
}

}  // namespace

int loop_lanes() {
  static const int lanes = lanes_from_environment();
  return lanes;
}

bool lanes_eligible(const LoopSetup& L) { return lanes_pack::step_lanes_eligible(L); }

void simulate_lanes(const LoopSetup* const* setups, const RelativePose* poses, RunResult* results,
                    std::size_t n) {
  const int K = loop_lanes();
  std::vector<std::size_t> jobs;
  StepLanesSetup S;
  std::memset(&S, 0, sizeof S);
  for (std::size_t i = 0; i < n; ++i) {
    bool in_lanes = K > 0 && lanes_eligible(*setups[i]);
    if (in_lanes) {
      const StepLanesSetup Si = lanes_pack::step_lanes_setup(*setups[i]);
      if (jobs.empty()) std::memcpy(&S, &Si, sizeof S);  // (the padding too)
      in_lanes = std::memcmp(&S, &Si, sizeof S) == 0;    // the scene and options of the first
    }
    if (in_lanes)
      jobs.push_back(i);
    else
      results[i] = simulate(*setups[i], poses[i]);
  }
  if (jobs.empty()) return;
#ifdef VSROBUST_LANES_AVX2
  if (K == 4) {
    run_in_lanes<4>(
        setups, poses, results, jobs, S,
        [](const StepLanesSetup& s, StepLanes<4>& x, int(&stop)[4]) {
          observe_lanes4_avx2(&s, &x, stop);
        },
        [](StepLanes<4>& x, double dt) { advance_lanes4_avx2(&x, dt); });
    return;
  }
#endif
  run_in_lanes<2>(
      setups, poses, results, jobs, S,
      [](const StepLanesSetup& s, StepLanes<2>& x, int(&stop)[2]) { observe_lanes<2>(s, x, stop); },
      [](StepLanes<2>& x, double dt) { advance_lanes<2>(x, dt); });
}

}  // namespace vsrobust::detail
