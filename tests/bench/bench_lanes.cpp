// SIMD across trials, measured on three stages (docs/performance.md, "SIMD across trials, sized
// and tried on three stages"): the pose update, the true quaternion and the two four-point
// homographies of K trials, scalar (the
// library's function for each) and in K lanes (lanes.hpp), with the build's
// baseline instructions (SSE2: a lane vector of K = 4 is two instructions) and with AVX2.
// Counters: items = trial-steps. The pose update's last argument is the regime: 0 a turn of
// |w| dt = 8.8e-4 a period (the series of exp_coefficients, a transient's command), 1 a turn
// of 2e-3 (the closed forms with sin and cos).
#include <benchmark/benchmark.h>

#include <array>
#include <memory>

#include "loop/lanes.hpp"
#include "loop/lanes_avx2.hpp"
#include "loop/lanes_pack.hpp"
#include "loop/simulate_lanes.hpp"
#include "vsrobust/geometry.hpp"
#include "vsrobust/homography.hpp"
#include "vsrobust/scene.hpp"
#include "vsrobust/simulator.hpp"

using namespace vsrobust;

namespace {

constexpr int kMaxLanes = 8;
constexpr double kDt = 0.001;

struct Batch {
  std::array<Matrix3d, kMaxLanes> R;
  std::array<Vector3d, kMaxLanes> x, v, w;
  alignas(64) double state[18 * kMaxLanes];  // the lanes' R, x, v, w (pose_update_zoh_soa)
};

Batch batch(int K, int regime) {
  Batch b;
  for (int l = 0; l < K; ++l) {
    b.R[l] = so3_exp(Vector3d(0.3 + 0.1 * l, -0.2, 0.5));
    b.x[l] = Vector3d(0.1 * l, -0.3, 3.0);
    b.v[l] = Vector3d(0.3, -0.2 + 0.01 * l, 0.1);
    const Vector3d w = Vector3d(0.4, 0.5 + 0.01 * l, -0.6);
    b.w[l] = regime == 0 ? w : Vector3d(2.0 * w.normalized());
    lanes_pack::put_pose(b.state, K, l, b.R[l], b.x[l], b.v[l], b.w[l]);
  }
  return b;
}

// Every iteration moves the poses on by one period under their held twists (R turns, x_f
// drifts by ~0.3 mm a period: finite over any run), as the loop's steps do.
void BM_LanesPoseUpdateScalar(benchmark::State& state) {
  const int K = static_cast<int>(state.range(0));
  Batch b = batch(K, static_cast<int>(state.range(1)));
  for (auto _ : state) {
    benchmark::DoNotOptimize(&b);
    for (int l = 0; l < K; ++l) pose_update_zoh(b.R[l], b.x[l], b.v[l], b.w[l], kDt);
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * K);
}
BENCHMARK(BM_LanesPoseUpdateScalar)->Args({1, 0})->Args({1, 1})->Args({4, 0})->Args({4, 1});

template <int K, void (*Update)(double*, double)>
void BM_LanesPoseUpdate(benchmark::State& state) {
  Batch b = batch(K, static_cast<int>(state.range(0)));
  for (auto _ : state) {
    benchmark::DoNotOptimize(&b);
    Update(b.state, kDt);
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * K);
}
BENCHMARK_TEMPLATE(BM_LanesPoseUpdate, 1, pose_update_zoh_soa<1>)->Arg(0)->Arg(1);
BENCHMARK_TEMPLATE(BM_LanesPoseUpdate, 2, pose_update_zoh_soa<2>)->Arg(0)->Arg(1);
BENCHMARK_TEMPLATE(BM_LanesPoseUpdate, 4, pose_update_zoh_soa<4>)->Arg(0)->Arg(1);

// The quaternion of K rotations (lane l: 0.5 + 0.3 l rad about a fixed axis, and for l = 3 a
// turn of 3 rad, which takes another of Shepperd's cases than the others).
std::array<Matrix3d, kMaxLanes> rotations(int K) {
  std::array<Matrix3d, kMaxLanes> r;
  for (int l = 0; l < K; ++l)
    r[l] = so3_exp((l == 3 ? 3.0 : 0.5 + 0.3 * l) * Vector3d(0.6, 0.8, 0.0));
  return r;
}

void BM_LanesQuaternionScalar(benchmark::State& state) {
  const int K = static_cast<int>(state.range(0));
  std::array<Matrix3d, kMaxLanes> R = rotations(K);
  std::array<Vector4d, kMaxLanes> q;
  for (auto _ : state) {
    benchmark::DoNotOptimize(&R);
    for (int l = 0; l < K; ++l) q[l] = quaternion_from_rotation(R[l]);
    benchmark::DoNotOptimize(&q);
  }
  state.SetItemsProcessed(state.iterations() * K);
}
BENCHMARK(BM_LanesQuaternionScalar)->Arg(1)->Arg(4);

template <int K, void (*Quaternion)(const double*, double*)>
void BM_LanesQuaternion(benchmark::State& state) {
  const std::array<Matrix3d, kMaxLanes> r = rotations(K);
  alignas(64) double R[9 * K], q[4 * K];
  for (int l = 0; l < K; ++l) lanes_pack::put(R, K, l, 0, r[l]);
  for (auto _ : state) {
    benchmark::DoNotOptimize(&R);
    Quaternion(R, q);
    benchmark::DoNotOptimize(&q);
  }
  state.SetItemsProcessed(state.iterations() * K);
}
BENCHMARK_TEMPLATE(BM_LanesQuaternion, 1, quaternion_from_rotation_soa<1>);
BENCHMARK_TEMPLATE(BM_LanesQuaternion, 2, quaternion_from_rotation_soa<2>);
BENCHMARK_TEMPLATE(BM_LanesQuaternion, 4, quaternion_from_rotation_soa<4>);

// The two homographies of K trials' steps: four points about the unit square (the prepared
// sides) and moving points about them, different in every lane; tol 1e-9, the loop's
// degenerate_tol (the proof without roots holds: the conditioning is not computed).
struct HomographyBatch {
  std::array<HomographySource, 2 * kMaxLanes> x;
  std::array<PlanarPointsPair, kMaxLanes> y;
  alignas(64) double h[kHEntries * 2 * kMaxLanes];  // homography_4pt_pair_soa's entries
};
constexpr double kDegenerateTol = 1e-9;

HomographyBatch homography_batch(int K) {
  HomographyBatch b;
  const int W = 2 * K;
  for (int l = 0; l < W; ++l) {
    const double a = 0.05 * l, c = 0.03 * (l % 3);
    b.x[l] = prepare_source({Vector3d(-1 + a, -1, 1), Vector3d(1, -1 + c, 1), Vector3d(1 - c, 1, 1),
                             Vector3d(-1, 1 - a, 1)});
    PlanarPoints y;
    for (int j = 0; j < 4; ++j) {
      y.u[j] = (j == 1 || j == 2 ? 1.1 : -0.9) + 0.01 * l;
      y.v[j] = (j >= 2 ? 0.95 : -1.05) - 0.02 * (l % 2);
      b.y[l / 2].u[j][l % 2] = y.u[j];
      b.y[l / 2].v[j][l % 2] = y.v[j];
    }
    lanes_pack::put_homography(b.h, W, l, b.x[l], y);
  }
  return b;
}

void BM_LanesHomographyPairScalar(benchmark::State& state) {
  const int K = static_cast<int>(state.range(0));
  HomographyBatch b = homography_batch(K);
  std::array<std::array<HomographyEstimate, 2>, kMaxLanes> out;
  for (auto _ : state) {
    benchmark::DoNotOptimize(&b);
    for (int t = 0; t < K; ++t)
      out[t] = homography_4pt_pair(b.x[2 * t], b.x[2 * t + 1], b.y[t], kDegenerateTol);
    benchmark::DoNotOptimize(&out);
  }
  state.SetItemsProcessed(state.iterations() * K);
}
BENCHMARK(BM_LanesHomographyPairScalar)->Arg(1)->Arg(2);

template <int K, void (*Pair)(double*, double)>
void BM_LanesHomographyPair(benchmark::State& state) {
  HomographyBatch b = homography_batch(K);
  for (auto _ : state) {
    benchmark::DoNotOptimize(&b);
    Pair(b.h, kDegenerateTol);
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * K);
}
BENCHMARK_TEMPLATE(BM_LanesHomographyPair, 1, homography_4pt_pair_soa<1>);
BENCHMARK_TEMPLATE(BM_LanesHomographyPair, 2, homography_4pt_pair_soa<2>);

// The whole image-mode step (lanes_step.hpp) of K paper-1 loops, started 700 steps apart and
// restarted at 5 000 steps or a status, as BM_StepImage and BM_StepImageTurns run theirs
// (bench_loop.cpp): items are trial-steps, to be compared with BM_StepImage's steps.
constexpr std::uint64_t kResetEvery = 5000;

template <int K>
struct StepBatch {
  LoopSetup L;
  LoopState s0;
  StepLanesSetup S;
  StepLanes<K> lanes;
};

// real_loop: the camera of bench_loop.cpp's BM_StepImageRealLoop (30 Hz, one frame of latency,
// 0.5 px noise quantized), else every period a noise-free frame.
template <int K>
void step_batch(StepBatch<K>& b, bool real_loop) {
  SimulationOptions o;
  o.measurement = MeasurementMode::image;
  LoopEffects fx;
  if (real_loop) {
    o.pixel_quantization = true;
    fx.frame_rate_hz = 30;
    fx.latency_frames = 1;
    fx.pixel_noise_px = 0.5;
  }
  const Scene scene = paper_scene();
  const Vector3d g = paper_gains(1);
  b.L = make_loop_setup(scene, paper_A_hat(1), Gains{g(0), g(1), g(2)}, o, fx,
                        ControllerKind::quaternion, NoiseKey{2010, 0});
  b.s0 = initial_state(b.L, relative_pose(paper_initial_camera(), scene.desired));
  b.S = lanes_pack::step_lanes_setup(b.L);
  for (int l = 0; l < K; ++l) {
    LoopState s = b.s0;
    for (int k = 0; k < 700 * l; ++k) {
      observe(b.L, s);
      advance(b.L, s);
    }
    lanes_pack::put_trial(b.lanes, l, b.L, s);
  }
}

template <int K, class Step>
void run_step_lanes(benchmark::State& state, Step step, bool real_loop = false) {
  auto b = std::make_unique<StepBatch<K>>();
  step_batch(*b, real_loop);
  std::int64_t resets = 0;
  for (auto _ : state) {
    int stop[K];
    step(b->S, b->lanes, stop);
    benchmark::ClobberMemory();
    for (int l = 0; l < K; ++l)
      if (stop[l] >= 0 || b->lanes.k[l] >= kResetEvery) {
        lanes_pack::put_trial(b->lanes, l, b->L, b->s0);
        ++resets;
      }
  }
  state.SetItemsProcessed(state.iterations() * K);
  state.counters["resets"] = static_cast<double>(resets);
}
template <int K>
void BM_LanesStep(benchmark::State& state) {
  run_step_lanes<K>(state, [](const StepLanesSetup& S, StepLanes<K>& s, int(&stop)[K]) {
    step_lanes<K>(S, s, stop);
  });
}
BENCHMARK_TEMPLATE(BM_LanesStep, 1);
BENCHMARK_TEMPLATE(BM_LanesStep, 2);
BENCHMARK_TEMPLATE(BM_LanesStep, 4);
void BM_LanesStepAvx2(benchmark::State& state) {
  run_step_lanes<4>(state, [](const StepLanesSetup& S, StepLanes<4>& s, int(&stop)[4]) {
    step_lanes4_avx2(&S, &s, stop);
  });
}
template <int K>
void BM_LanesStepRealLoop(benchmark::State& state) {
  run_step_lanes<K>(
      state,
      [](const StepLanesSetup& S, StepLanes<K>& s, int(&stop)[K]) { step_lanes<K>(S, s, stop); },
      true);
}
BENCHMARK_TEMPLATE(BM_LanesStepRealLoop, 2);
void BM_LanesStepRealLoopAvx2(benchmark::State& state) {
  run_step_lanes<4>(
      state,
      [](const StepLanesSetup& S, StepLanes<4>& s, int(&stop)[4]) {
        step_lanes4_avx2(&S, &s, stop);
      },
      true);
}

// The AVX2 ones only where the processor has AVX2.
const bool kAvx2 = [] {
  if (vsrobust::detail::lanes_avx2()) {  // (it reads the processor's features, before main)
    benchmark::RegisterBenchmark("BM_LanesPoseUpdateAvx2/4",
                                 BM_LanesPoseUpdate<4, pose_update_zoh_lanes4_avx2>)
        ->Arg(0)
        ->Arg(1);
    benchmark::RegisterBenchmark("BM_LanesPoseUpdateAvx2/8",
                                 BM_LanesPoseUpdate<8, pose_update_zoh_lanes8_avx2>)
        ->Arg(0);
    benchmark::RegisterBenchmark("BM_LanesQuaternionAvx2/4",
                                 BM_LanesQuaternion<4, quaternion_from_rotation_lanes4_avx2>);
    benchmark::RegisterBenchmark("BM_LanesHomographyPairAvx2/2",
                                 BM_LanesHomographyPair<2, homography_4pt_pair_lanes2_avx2>);
    benchmark::RegisterBenchmark("BM_LanesHomographyPairAvx2/4",
                                 BM_LanesHomographyPair<4, homography_4pt_pair_lanes4_avx2>);
    benchmark::RegisterBenchmark("BM_LanesStepAvx2/4", BM_LanesStepAvx2);
    benchmark::RegisterBenchmark("BM_LanesStepRealLoopAvx2/4", BM_LanesStepRealLoopAvx2);
  }
  return true;
}();

}  // namespace
