// Micro-benchmarks of the closed loop (one observe + advance step, image / oracle / noisy image),
// one whole paper-1 run, the four-point homography against the DLT it replaces, and each stage
// of the image-mode step on its own (BM_Stage*: docs/performance.md adds them up).
//
// The per-step benchmarks start from the paper's initial pose (simulation 1: A_hat =
// paper_A_hat(1), gains 5, 2, 3) and restart from it, by copying a saved initial LoopState,
// every kResetEvery steps (or on a terminal status), so the loop is timed in its transient
// regime rather than sitting at the converged equilibrium. The copy is a few hundred bytes,
// negligible against a step, and is timed with it (PauseTiming would cost more than a step).
#include <benchmark/benchmark.h>

#include <array>
#include <cstdint>
#include <vector>

#include "vsrobust/geometry.hpp"
#include "vsrobust/homography.hpp"
#include "vsrobust/scene.hpp"
#include "vsrobust/simulator.hpp"

using namespace vsrobust;

namespace {

constexpr std::uint64_t kResetEvery = 5000;  // 5 s of simulated time at dt = 1 ms

LoopSetup paper1_setup(const SimulationOptions& o, const LoopEffects& fx = {}) {
  const Scene scene = paper_scene();
  const Vector3d g = paper_gains(1);
  return make_loop_setup(scene, paper_A_hat(1), Gains{g(0), g(1), g(2)}, o, fx,
                         ControllerKind::quaternion, NoiseKey{2010, 0});
}

RelativePose paper_pose() { return relative_pose(paper_initial_camera(), paper_scene().desired); }

void run_steps(benchmark::State& state, const SimulationOptions& o, const LoopEffects& fx = {}) {
  const LoopSetup L = paper1_setup(o, fx);
  const LoopState s0 = initial_state(L, paper_pose());
  LoopState s = s0;
  std::int64_t resets = 0;
  for (auto _ : state) {
    const std::optional<Status> st = observe(L, s);
    benchmark::DoNotOptimize(st);
    advance(L, s);
    benchmark::DoNotOptimize(s.R.data());
    benchmark::ClobberMemory();
    if (st || s.k >= kResetEvery) {
      s = s0;
      ++resets;
    }
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["resets"] = static_cast<double>(resets);
}

void BM_StepImage(benchmark::State& state) {
  SimulationOptions o;
  o.measurement = MeasurementMode::image;
  run_steps(state, o);
}
BENCHMARK(BM_StepImage);

// K independent loops of BM_StepImage stepped in turn (observe + advance of loop 1, then of
// loop 2, ...), started 700 steps apart; items are trial-steps. Whether whole steps of
// different trials overlap in the processor (they share no data): if the step were bound by
// the latency of its chain of dependent operations and the out-of-order window spanned a
// step, K > 1 would do more trial-steps per second (docs/performance.md).
void BM_StepImageTurns(benchmark::State& state) {
  SimulationOptions o;
  o.measurement = MeasurementMode::image;
  const int K = static_cast<int>(state.range(0));
  const LoopSetup L = paper1_setup(o);
  const LoopState s0 = initial_state(L, paper_pose());
  std::vector<LoopState> s(static_cast<std::size_t>(K), s0);
  for (int l = 0; l < K; ++l)
    for (int k = 0; k < 700 * l; ++k) {
      observe(L, s[l]);
      advance(L, s[l]);
    }
  for (auto _ : state) {
    for (LoopState& sl : s) {
      const std::optional<Status> st = observe(L, sl);
      benchmark::DoNotOptimize(st);
      advance(L, sl);
      if (st || sl.k >= kResetEvery) sl = s0;
    }
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * K);
}
BENCHMARK(BM_StepImageTurns)->Arg(1)->Arg(2)->Arg(4);

void BM_StepOracle(benchmark::State& state) {
  SimulationOptions o;
  o.measurement = MeasurementMode::oracle;
  run_steps(state, o);
}
BENCHMARK(BM_StepOracle);

void BM_StepImageNoise(benchmark::State& state) {
  SimulationOptions o;
  o.measurement = MeasurementMode::image;
  LoopEffects noise;
  noise.pixel_noise_px = 0.01;
  run_steps(state, o, noise);
}
BENCHMARK(BM_StepImageNoise);

// The camera of noise-sweep.json and lab-real-loop.json: 30 Hz (a frame every 33rd period at
// dt = 1 ms), one frame of latency, 0.5 px noise quantized to whole pixels (bench_lanes.cpp's
// BM_LanesStepRealLoop steps the same loop in lanes).
void BM_StepImageRealLoop(benchmark::State& state) {
  SimulationOptions o;
  o.measurement = MeasurementMode::image;
  o.pixel_quantization = true;
  LoopEffects fx;
  fx.frame_rate_hz = 30;
  fx.latency_frames = 1;
  fx.pixel_noise_px = 0.5;
  run_steps(state, o, fx);
}
BENCHMARK(BM_StepImageRealLoop);

// One whole simulate() of paper simulation 1: 20 s at dt = 1 ms, run to t_max (20000 steps).
void BM_PaperRun(benchmark::State& state) {
  SimulationOptions o;
  o.measurement = MeasurementMode::image;
  o.dt = 0.001;
  o.t_max = 20;
  o.stop_on_convergence = false;
  const LoopSetup L = paper1_setup(o);
  const RelativePose pose = paper_pose();
  std::int64_t steps = 0;
  int status = -1;
  for (auto _ : state) {
    const RunResult r = simulate(L, pose);
    benchmark::DoNotOptimize(r);
    steps += static_cast<std::int64_t>(r.steps);
    status = static_cast<int>(r.status);
  }
  state.SetItemsProcessed(steps);
  state.counters["steps_per_run"] =
      state.iterations() > 0 ? static_cast<double>(steps) / static_cast<double>(state.iterations())
                             : 0;
  state.counters["status"] = status;  // 0 converged (held at t_max), 1 timeout
}
BENCHMARK(BM_PaperRun)->Unit(benchmark::kMillisecond);

// The homography inputs of the loop at the paper's initial pose: the desired normalised
// estimates m_hat_i* = A_hat^-1 p_i* and the current m_hat_i = A_hat^-1 p_i.
struct HomographyInput {
  std::array<Vector3d, 4> x, y;
};
HomographyInput paper_normalised_points() {
  const LoopSetup L = paper1_setup(SimulationOptions{});
  const RelativePose pose = paper_pose();
  HomographyInput in;
  for (int i = 0; i < 4; ++i) {
    in.x[i] = L.view.m_hat_star[i];
    const Vector3d xi = pose.R * L.x_star[i] + pose.x_f;
    in.y[i] = L.view.A_hat_inv * project(L.A, xi);
  }
  return in;
}

void BM_Homography4pt(benchmark::State& state) {
  HomographyInput in = paper_normalised_points();
  for (auto _ : state) {
    benchmark::DoNotOptimize(in.x.data());
    benchmark::DoNotOptimize(in.y.data());
    const HomographyEstimate h = homography_4pt(in.x, in.y);
    benchmark::DoNotOptimize(h);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_Homography4pt);

void BM_HomographyDLT4(benchmark::State& state) {
  HomographyInput in = paper_normalised_points();
  for (auto _ : state) {
    benchmark::DoNotOptimize(in.x.data());
    benchmark::DoNotOptimize(in.y.data());
    const HomographyEstimate h = homography_dlt<4>(in.x, in.y);
    benchmark::DoNotOptimize(h);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_HomographyDLT4);

// The stages of one image-mode step at the paper's initial pose (simulation 1), each on its own
// with its inputs prepared once: what observe() and advance() spend their time on. The
// projection of the eight points and the bookkeeping of observe() are not functions of their
// own; BM_StageObserve (all of observe(), which does not move the camera, so it can be
// repeated at one state) minus the measurement, quaternion and command stages is their cost.
struct StageInput {
  LoopSetup L;
  LoopState s;
  PixelSet p, p_v;  // the pixels of the initial frame
  Measurement m;
  QuaternionEstimate qh;
};
StageInput stage_input() {
  SimulationOptions o;
  o.measurement = MeasurementMode::image;
  StageInput in{paper1_setup(o), {}, {}, {}, {}, {}};
  in.s = initial_state(in.L, paper_pose());
  for (int i = 0; i < 4; ++i) {
    in.p.push_back(project(in.L.A, in.s.R * in.L.x_star[i] + in.s.x_f));
    in.p_v.push_back(project(in.L.A, in.s.R * in.L.m_v_star[i]));
  }
  in.m = measure_image(in.L.view, in.p, in.p_v);
  in.qh = estimate_quaternion(in.m.R_hat);
  return in;
}

void BM_StageObserve(benchmark::State& state) {
  StageInput in = stage_input();
  for (auto _ : state) {
    const std::optional<Status> st = observe(in.L, in.s);
    benchmark::DoNotOptimize(st);
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_StageObserve);

void BM_StageMeasureImage(benchmark::State& state) {
  const StageInput in = stage_input();
  for (auto _ : state) {
    benchmark::DoNotOptimize(&in.p);
    const Measurement m = measure_image(in.L.view, in.p, in.p_v);
    benchmark::DoNotOptimize(m);
  }
}
BENCHMARK(BM_StageMeasureImage);

void BM_StageHomographyPair(benchmark::State& state) {
  const StageInput in = stage_input();
  PlanarPointsPair y;
  for (int i = 0; i < 4; ++i) {
    const Vector3d a = in.L.view.A_hat_inv * in.p_v[i], b = in.L.view.A_hat_inv * in.p[i];
    y.u[i] = detail::Lanes(a.x() / a.z(), b.x() / b.z());
    y.v[i] = detail::Lanes(a.y() / a.z(), b.y() / b.z());
  }
  for (auto _ : state) {
    benchmark::DoNotOptimize(&y);
    const auto h = homography_4pt_pair(in.L.view.vanishing, in.L.view.targets, y);
    benchmark::DoNotOptimize(h);
  }
}
BENCHMARK(BM_StageHomographyPair);

void BM_StageEstimateQuaternion(benchmark::State& state) {
  const StageInput in = stage_input();
  for (auto _ : state) {
    benchmark::DoNotOptimize(&in.m);
    const QuaternionEstimate q = estimate_quaternion(in.m.R_hat);
    benchmark::DoNotOptimize(q);
  }
}
BENCHMARK(BM_StageEstimateQuaternion);

void BM_StageCommands(benchmark::State& state) {
  const StageInput in = stage_input();
  const Vector3d u = in.qh.u_plus;
  for (auto _ : state) {
    benchmark::DoNotOptimize(&in.m);
    const Twist t = control_commands(*in.L.law, ControlInput{in.m, in.qh, u, in.L.law_gains, 0.0});
    benchmark::DoNotOptimize(t);
  }
}
BENCHMARK(BM_StageCommands);

void BM_StageQuaternionFromRotation(benchmark::State& state) {
  const StageInput in = stage_input();
  for (auto _ : state) {
    benchmark::DoNotOptimize(&in.s);
    const Vector4d q = quaternion_from_rotation(in.s.R);
    benchmark::DoNotOptimize(q);
  }
}
BENCHMARK(BM_StageQuaternionFromRotation);

void BM_StagePoseUpdate(benchmark::State& state) {
  const StageInput in = stage_input();
  const Vector3d v(0.3, -0.2, 0.1), w(0.4, 0.5, -0.6);  // rad/s, m/s: a transient's command
  for (auto _ : state) {
    Matrix3d R = in.s.R;
    Vector3d x_f = in.s.x_f;
    benchmark::DoNotOptimize(R.data());
    pose_update_zoh(R, x_f, v, w, 0.001);
    benchmark::DoNotOptimize(R.data());
    benchmark::DoNotOptimize(x_f.data());
  }
}
BENCHMARK(BM_StagePoseUpdate);

void BM_StagePathMetrics(benchmark::State& state) {
  StageInput in = stage_input();
  observe(in.L, in.s);
  PathMetrics path;
  path.start(Vector3d(0, 0, 3.5), Eigen::Vector2d(320, 240));
  double t = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(&in.s);
    path.add(t, in.s.R, in.s.x_f, in.s.q, in.s.pixels, false, false, in.s.v, in.s.omega);
    t += 0.001;
    benchmark::ClobberMemory();
  }
  benchmark::DoNotOptimize(path.stats());
}
BENCHMARK(BM_StagePathMetrics);

// Real targets (issue 16): one observe + advance step on the lab camera with an N-point board
// (N = 4: its corners, the minimal solution; N = 20, 35, 100: 5 x 4, 7 x 5, 10 x 10 grids of
// 3 cm, the DLT) and the lab's four vanishing directions (minimal for N = 4, else the DLT, so
// that only N changes between the DLT rows); pixel noise 0.5 px, a frame every control period
// (every step measures). Arg 0: N; arg 1: 1 for the DLT also at N = 4.
Scene board_scene(int n) {
  Scene s = lab_scene();
  const int cols = n == 4 ? 2 : n == 20 ? 5 : n == 35 ? 7 : 10, rows = n / cols;
  const double pitch = n == 4 ? 0.18 : 0.03;
  s.O.clear();
  for (int j = 0; j < rows; ++j)
    for (int i = 0; i < cols; ++i)
      s.O.push_back(Vector3d(pitch * ((cols - 1) / 2.0 - i), pitch * ((rows - 1) / 2.0 - j), 0));
  if (n == 4) s.O = {s.O[0], s.O[2], s.O[3], s.O[1]};  // the paper's order round the square
  return s;
}

void BM_StepBoard(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const bool dlt = n > 4 || state.range(1) != 0;
  const Scene scene = board_scene(n);
  SimulationOptions o;
  o.homography = o.vanishing_homography = dlt ? HomographyMethod::dlt : HomographyMethod::minimal;
  LoopEffects fx;
  fx.pixel_noise_px = 0.5;
  const LoopSetup L = make_loop_setup(scene, scene.A, Gains{5, 2, 3}, o, fx,
                                      ControllerKind::quaternion, NoiseKey{16, 0});
  RelativePose pose;
  pose.R = so3_exp(Vector3d(0.2, -0.1, 0.3));
  pose.x_f = Vector3d(0.02, -0.01, 0.05);
  const LoopState s0 = initial_state(L, pose);
  LoopState s = s0;
  for (auto _ : state) {
    const std::optional<Status> st = observe(L, s);
    benchmark::DoNotOptimize(st);
    advance(L, s);
    benchmark::DoNotOptimize(s.R.data());
    benchmark::ClobberMemory();
    if (st || s.k >= kResetEvery) s = s0;
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_StepBoard)->Args({4, 0})->Args({4, 1})->Args({20, 0})->Args({35, 0})->Args({100, 0});

// The target homography alone at N = 4, 20, 35, 100: homography_dlt_n with its fixed side
// prepared (as in the loop); arg 1 = 0 at N = 4: homography_4pt instead.
void BM_HomographyBoard(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const Scene scene = board_scene(n);
  Points x = points_in_desired(scene), y(x.size());
  const Matrix3d R = so3_exp(Vector3d(0.2, -0.1, 0.3));
  for (int i = 0; i < x.size(); ++i) {
    y[i] = R * x[i] + Vector3d(0.02, -0.01, 0.05);
    y[i] /= y[i].z();
    x[i] /= x[i].z();
  }
  const DltSource src = prepare_dlt_source(x);
  const PlanarSet yp = dehomogenise(y);
  const std::array<Vector3d, 4> x4{x[0], x[1], x[2], x[3]};
  const HomographySource src4 = prepare_source(x4);
  PlanarPoints y4;
  for (int i = 0; i < 4; ++i) {
    y4.u[i] = yp[i].x();
    y4.v[i] = yp[i].y();
  }
  const bool minimal = n == 4 && state.range(1) == 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(&yp);
    const HomographyEstimate h = minimal ? homography_4pt(src4, y4) : homography_dlt_n(src, yp);
    benchmark::DoNotOptimize(h);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_HomographyBoard)
    ->Args({4, 0})
    ->Args({4, 1})
    ->Args({20, 1})
    ->Args({35, 1})
    ->Args({100, 1});

}  // namespace

BENCHMARK_MAIN();
