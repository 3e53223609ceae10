#include "loop/simulate_lanes.hpp"

#include <array>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "loop/lanes_pack.hpp"
#ifdef VSROBUST_LANES_AVX2
#include "loop/lanes_avx2.hpp"
#endif

namespace vsrobust::detail {

namespace {

// Every build runs the lanes: the step's arithmetic is step_kernel.hpp's on both paths, summed in
// its written order and compiled without FMA contraction (CMakeLists.txt), so a build's rows do
// not depend on the path whatever its instructions (docs/determinism.md; a build for another
// processor checks it with scripts/native_lanes_check.sh).
int lanes_from_environment() {
  const char* v = std::getenv("VSROBUST_LANES");
  const std::string s = v ? v : "auto";
  if (s == "off" || s == "0" || s == "1") return 0;
  if (s == "2") return 2;
  return lanes_avx2() ? 4 : 2;
}

// The lane functions of K lanes: observe, the bookkeeping (record_lanes) and advance.
template <int K>
struct LaneCalls;
#ifdef VSROBUST_LANES_AVX2
template <>
struct LaneCalls<4> {  // (the AVX2 object's)
  static void observe(const StepLanesSetup& s, StepLanes<4>& x, int (&stop)[4]) {
    observe_lanes4_avx2(&s, &x, stop);
  }
  static void record(const StepLanesSetup& s, StepLanes<4>& x, unsigned path, unsigned numbers) {
    record_lanes4_avx2(&s, &x, path, numbers);
  }
  static void advance(StepLanes<4>& x, double dt) { advance_lanes4_avx2(&x, dt); }
};
#endif
template <>
struct LaneCalls<2> {
  static void observe(const StepLanesSetup& s, StepLanes<2>& x, int (&stop)[2]) {
    observe_lanes<2>(s, x, stop);
  }
  static void record(const StepLanesSetup& s, StepLanes<2>& x, unsigned path, unsigned numbers) {
    record_lanes<2>(s, x, path, numbers);
  }
  static void advance(StepLanes<2>& x, double dt) { advance_lanes<2>(x, dt); }
};

// The source's trials, K at a time: observe every lane, the run's bookkeeping of every lane in
// lanes (record_lanes: the path metrics' sample and RunRecorder's numbers), the rest of it for
// each lane's run (RunRecorder::after_observe, on what it reads of the lane's state, read into
// a LoopState), advance every lane; a lane whose run ended takes the next trial after the
// advance. The first trial on the fast path sets the scene and options the lanes share (S); a
// trial off the fast path, or with other constants than S, runs through simulate() when it is
// drawn.
//
// The frames in phase: a lane's frame work (its noise, the homographies, the estimate and the
// law) is done in all lanes at once, at every step where one lane takes a frame; a trial takes one
// at its steps k with k % P = 0 (P = frame_period_steps). A trial drawn at a lane-step s with
// s % P != 0 waits, its lane idle, until s % P = 0, so that the lanes' frames fall on the same
// steps: with P = 33 (30 Hz at 1 ms) and four lanes out of phase, 4/33 of the steps did the
// frame work, in phase 1/33. The wait is taken only while it is at most 1/32 of the mean length
// of the runs ended so far (a sweep of runs that end within a frame or two does not wait).
// Where a trial starts changes nothing of its run: its rows are the same either way.
template <int K>
void run_in_lanes(LaneSource& source) {
  auto lanes = std::make_unique<StepLanes<K>>();
  std::vector<LoopState> view(K);  // (a LoopState carries its frame ring: on the heap)
  std::array<std::optional<RunRecorder>, K> run;
  // run[l]'s path metrics and numbers, which the lanes compute (record_lanes)
  std::array<PathMetrics*, K> path{};
  std::array<RecorderNumbers<double>*, K> numbers{};
  std::array<std::size_t, K> job{};
  std::optional<StepLanesSetup> S;
  // (for lanes with nothing left to run: a copy of the first trial, the source may free its
  // setups)
  std::optional<LoopSetup> spare;
  RelativePose spare_pose;
  // the frames in phase (above): the lane-step the lanes take next, the runs ended and their
  // steps, and the trial a lane waits to start (its setup kept by the source until done())
  std::uint64_t step = 0, ended_runs = 0, ended_steps = 0;
  struct Waiting {
    const LoopSetup* L = nullptr;
    RelativePose pose;
  };
  std::array<Waiting, K> waiting{};
  auto start = [&](int l, const LoopSetup& L, const RelativePose& pose) {
    lanes_pack::put_trial(*lanes, l, L, initial_state(L, pose));
    run[l].emplace(L);
    path[l] = &run[l]->take_path_metrics();
    numbers[l] = &run[l]->take_numbers();
    put_lane(lanes->path, l, path[l]->accumulator());
    put_lane(lanes->numbers, l, *numbers[l]);
  };
  // The next trial for the lanes, running the others as they come.
  auto draw = [&](const LoopSetup*& L, RelativePose& pose, std::size_t& id) {
    while (source.next(L, pose, id)) {
      if (lanes_pack::fast_path(*L)) {
        const StepLanesSetup Si = lanes_pack::step_lanes_setup(*L);
        if (!S) {
          S.emplace();
          std::memcpy(&*S, &Si, sizeof Si);  // (the padding too: compared with memcmp)
          spare.emplace(*L);
          spare_pose = pose;
          return true;
        }
        if (std::memcmp(&*S, &Si, sizeof Si) == 0) return true;
      }
      source.done(id, simulate(*L, pose));
    }
    return false;
  };
  auto fill = [&](int l) {
    const LoopSetup* L = nullptr;
    RelativePose pose;
    if (draw(L, pose, job[l])) {
      const std::uint64_t P = L->frame_period_steps, wait = (P - step % P) % P;
      if (wait == 0 || wait * 32 * ended_runs > ended_steps) return start(l, *L, pose);
      waiting[l] = {L, pose};
    }
    // none left, or waiting: the lane steps a fresh copy of the first, and is not read
    if (spare) lanes_pack::put_trial(*lanes, l, *spare, initial_state(*spare, spare_pose));
  };
  for (int l = 0; l < K; ++l) fill(l);
  for (;;) {
    bool any = false;
    for (int l = 0; l < K; ++l) {
      Waiting& w = waiting[l];
      if (w.L && step % w.L->frame_period_steps == 0) {
        start(l, *w.L, w.pose);
        w.L = nullptr;
      }
      any = any || run[l].has_value() || w.L;
    }
    if (!any) break;  // (a lane ran a trial: S and spare are set)
    int stop[K];
    LaneCalls<K>::observe(*S, *lanes, stop);
    unsigned path_take = 0, numbers_take = 0;  // (RunRecorder::after_observe's tests: bit l)
    for (int l = 0; l < K; ++l) {
      const bool numbers_l = run[l] && stop[l] < 0;
      numbers_take |= unsigned{numbers_l} << l;
      path_take |= unsigned{numbers_l || (run[l] && stop[l] == static_cast<int>(Status::fov))} << l;
    }
    LaneCalls<K>::record(*S, *lanes, path_take, numbers_take);
    // What after_observe reads is read out after the bookkeeping in lanes, not just before
    // after_observe: its loads of what had just been written in smaller pieces (an optional,
    // GCC 12's, from a 4-byte and a 1-byte store) failed their store-to-load forwarding, a
    // stall every lane-step (perf annotate: half of this loop's time, a quarter of
    // after_observe's).
    std::array<std::optional<Status>, K> st;
    for (int l = 0; l < K; ++l) {
      if (stop[l] >= 0) st[l] = static_cast<Status>(stop[l]);
      if (!run[l]) continue;
      lanes_pack::read_recorded(*lanes, l, view[l]);
      RecorderNumbers<double>& n = *numbers[l];  // (this step's, which after_observe reads)
      n.qv2 = lanes->numbers.qv2[l];
      n.e2 = lanes->numbers.e2[l];
      n.pixel_max2 = lanes->numbers.pixel_max2[l];
      n.pixel_err2 = lanes->numbers.pixel_err2[l];
    }
    bool ended[K] = {};
    for (int l = 0; l < K; ++l) {
      if (!run[l]) continue;
      if (!run[l]->after_observe(view[l], st[l])) {
        get_lane(lanes->path, l, path[l]->accumulator());
        get_lane(lanes->numbers, l, *numbers[l]);
        const RunResult r = run[l]->finish(view[l]);
        run[l].reset();
        ++ended_runs;
        ended_steps += lanes->k[l];
        ended[l] = true;
        source.done(job[l], r);  // (after the recorder: the source may free the setup)
      }
    }
    LaneCalls<K>::advance(*lanes, S->dt);
    ++step;
    for (int l = 0; l < K; ++l)
      if (ended[l]) fill(l);
  }
}

// frame_map_lanes, K runs at a time.
template <int K>
void map_in_lanes(const LoopSetup& L, MapRun* runs, std::size_t n) {
  const StepLanesSetup S = lanes_pack::step_lanes_setup(L);
  const LoopState s0 = initial_state(L, RelativePose{});
  // (one a thread, zeroed once: a sweep maps every trial, and StepLanes is ~220 kB, its ring
  // sized for 64 points; put_trial sets every field a step reads, the ring where a lane has
  // latency)
  thread_local const std::unique_ptr<StepLanes<K>> kept = std::make_unique<StepLanes<K>>();
  StepLanes<K>* const lanes = kept.get();
  const int lat = L.effects.latency_frames;
  const std::uint64_t P = L.frame_period_steps, f0 = static_cast<std::uint64_t>(lat);
  for (std::size_t i0 = 0; i0 < n; i0 += K) {
    MapRun* run[K];
    MapRun spare[K];  // (lanes past n run a copy of the last run, and are not read)
    for (int l = 0; l < K; ++l) {
      const std::size_t i = i0 + static_cast<std::size_t>(l);
      run[l] = i < n ? runs + i : &(spare[l] = runs[n - 1]);
      lanes_pack::put_trial(*lanes, l, L, s0);
      run[l]->status = -1;
      run[l]->observes = 0;
    }
    const auto set_pose = [&](int j, std::uint64_t k) {
      for (int l = 0; l < K; ++l) {
        const Matrix3d& R = run[l]->R[j];
        const Vector3d& x = run[l]->x_f[j];
        for (int e = 0; e < 9; ++e) lanes->pose.R[e][l] = R(e / 3, e % 3);
        for (int e = 0; e < 3; ++e) lanes->pose.x[e][l] = x(e);
        lanes->k[l] = k;
      }
    };
    const auto observed = [&] {
      int stop[K];
      LaneCalls<K>::observe(S, *lanes, stop);
      for (int l = 0; l < K; ++l) {
        if (run[l]->status >= 0) continue;
        ++run[l]->observes;
        if (stop[l] >= 0)
          run[l]->status = stop[l];
        else if (lanes->rejected[l] >= 0)
          run[l]->status = static_cast<int>(Status::degenerate);
      }
    };
    for (int j = lat; j >= 1; --j) {
      set_pose(j, (f0 - static_cast<std::uint64_t>(j)) * P);
      observed();
    }
    set_pose(0, f0 * P);
    for (std::uint64_t i = 0; i < P; ++i) {
      observed();
      LaneCalls<K>::advance(*lanes, S.dt);
    }
    for (int l = 0; l < K; ++l)
      for (int e = 0; e < 9; ++e) {
        run[l]->R_out(e / 3, e % 3) = lanes->pose.R[e][l];
        if (e < 3) run[l]->x_f_out(e) = lanes->pose.x[e][l];
      }
  }
}

// simulate_lanes on arrays.
class ArraySource : public LaneSource {
 public:
  ArraySource(const LoopSetup* const* setups, const RelativePose* poses, RunResult* results,
              std::size_t n)
      : setups_(setups), poses_(poses), results_(results), n_(n) {}
  bool next(const LoopSetup*& setup, RelativePose& pose, std::size_t& id) override {
    if (i_ >= n_) return false;
    setup = setups_[i_], pose = poses_[i_], id = i_;
    ++i_;
    return true;
  }
  void done(std::size_t id, const RunResult& result) override { results_[id] = result; }

 private:
  const LoopSetup* const* setups_;
  const RelativePose* poses_;
  RunResult* results_;
  std::size_t n_, i_ = 0;
};

}  // namespace

bool lanes_avx2() {
#ifdef VSROBUST_LANES_AVX2
  __builtin_cpu_init();  // (callable before main: static initialisers may ask)
  return __builtin_cpu_supports("avx2");
#else
  return false;
#endif
}

int loop_lanes() {
  static const int lanes = lanes_from_environment();
  return lanes;
}

void simulate_lanes(LaneSource& source) {
  const int K = loop_lanes();
  if (K == 0) {
    const LoopSetup* L = nullptr;
    RelativePose pose;
    std::size_t id = 0;
    while (source.next(L, pose, id)) source.done(id, simulate(*L, pose));
    return;
  }
#ifdef VSROBUST_LANES_AVX2
  if (K == 4) {
    run_in_lanes<4>(source);
    return;
  }
#endif
  run_in_lanes<2>(source);
}

bool frame_map_lanes(const LoopSetup& L, MapRun* runs, std::size_t n) {
  const int K = loop_lanes();
  if (K == 0 || !lanes_pack::fast_path(L)) return false;
#ifdef VSROBUST_LANES_AVX2
  if (K == 4) {
    map_in_lanes<4>(L, runs, n);
    return true;
  }
#endif
  map_in_lanes<2>(L, runs, n);
  return true;
}

void simulate_lanes(const LoopSetup* const* setups, const RelativePose* poses, RunResult* results,
                    std::size_t n) {
  ArraySource source(setups, poses, results, n);
  simulate_lanes(source);
}

}  // namespace vsrobust::detail
