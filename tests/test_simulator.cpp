#include <catch2/catch.hpp>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

#include "loop/loop_internal.hpp"
#include "test_util.hpp"
#include "tolerances.hpp"
#include "vsrobust/conditions.hpp"
#include "vsrobust/experiment.hpp"
#include "vsrobust/lens.hpp"
#include "vsrobust/random.hpp"
#include "vsrobust/sampling.hpp"
#include "vsrobust/simulator.hpp"
#include "vsrobust/trial.hpp"

using namespace vsrobust;
using namespace vsrobust::test;

namespace {
struct PaperRun {
  RunResult result;
  Trajectory trajectory;
};
PaperRun run_paper(int sim, SimulationOptions o, int every = 10) {
  const Scene scene = paper_scene();
  const Vector3d g = paper_gains(sim);
  const LoopSetup L = make_loop_setup(scene, paper_A_hat(sim), Gains{g(0), g(1), g(2)}, o);
  PaperRun r;
  r.result =
      simulate(L, relative_pose(paper_initial_camera(), scene.desired), &r.trajectory, every);
  return r;
}
SimulationOptions converge_options() {
  SimulationOptions o;
  o.t_max = 30;
  o.tol_qv = kConverged;
  o.tol_e = kConverged;
  return o;
}
double max_qv(const Trajectory& t) {
  double m = 0;
  for (const auto& q : t.q) m = std::max(m, q.tail<3>().norm());
  return m;
}
}  // namespace

TEST_CASE(
    "Theorem 1 (46): the three simulations of section 8 converge within 30 s, resolved sign, both "
    "modes",
    "[simulator][paper]") {
  for (int sim = 1; sim <= 3; ++sim)
    for (MeasurementMode mode : {MeasurementMode::image, MeasurementMode::oracle}) {
      SimulationOptions o = converge_options();
      o.measurement = mode;
      const RunResult r = run_paper(sim, o).result;
      INFO("simulation " << sim << " mode "
                         << (mode == MeasurementMode::image ? "image" : "oracle"));
      CHECK(r.status == Status::converged);
      CHECK(r.t_conv < 30);
      CHECK(r.final_qv_norm < kConverged);
      CHECK(r.final_e_norm < kConverged);
      CHECK(r.sign_flips == 0);
      CHECK(r.decay_rate > 0);
    }
}

TEST_CASE(
    "Remark 1: continuity with either initial branch converges, the minus branch turns the long "
    "way round",
    "[simulator][paper]") {
  for (int sim = 1; sim <= 3; ++sim) {
    SimulationOptions o = converge_options();
    o.sign = SignPolicy::continuity;
    o.initial_branch = Branch::plus;
    const PaperRun plus = run_paper(sim, o);
    o.initial_branch = Branch::minus;
    const PaperRun minus = run_paper(sim, o, 1);
    INFO("simulation " << sim);
    CHECK(plus.result.status == Status::converged);
    CHECK(minus.result.status == Status::converged);
    CHECK(minus.result.final_qv_norm < kConverged);
    // Long way round: ||q_v|| = sin(theta/2) passes through 1 at theta = pi.
    CHECK(max_qv(minus.trajectory) == Approx(1.0).margin(kLongWay));
    CHECK(max_qv(plus.trajectory) < 0.9);
    // Remark 1's V on a quaternion continuous through theta = pi ends near 0.
    CHECK(minus.trajectory.V.back() < 1e-8);
  }
}

TEST_CASE("(50)-(54) V does not increase beyond O(dt^2) where (47)-(49) hold", "[simulator]") {
  const Scene scene = paper_scene();
  const Matrix3d A_hat = paper_A_hat(1);
  const Gains gains{5, 8, 20};  // above the true-value bounds 7.08 / 19.31
  const Matrix3d At = calibration_error(A_hat, scene.A);
  const Vector3d x1 = points_in_desired(scene)[0];
  REQUIRE(check_conditions(At, gains, Bounds{}, x1.z(), normalise(x1).norm()).cond_49_true);
  SimulationOptions o = converge_options();
  o.measurement = MeasurementMode::oracle;
  const LoopSetup L = make_loop_setup(scene, A_hat, gains, o);
  const RunResult r = simulate(L, relative_pose(paper_initial_camera(), scene.desired));
  CHECK(r.status == Status::converged);
  CHECK(r.max_V_increase <= kLyapunovStep * o.dt * o.dt);
  CHECK(r.Vp_increase_ratio <= 1.0);  // within the O(dt^2) allowance, relative to V'(k)
  CHECK(r.Vc_increase_ratio <= 1.0);  // V_c, c = c_max / 2, likewise
}

TEST_CASE(
    "(51) V' does not increase beyond O(dt^2) where the sharper condition holds and (49) does not",
    "[simulator][sharper]") {
  const Scene scene = paper_scene();
  const Matrix3d A_hat = paper_A_hat(1);
  const Gains gains{5, 6,
                    2};  // K_v1 + K_v2 = 8 > 7.08 (the sum bound), K_v1 = 6 < 7.08: (49) fails
  const Matrix3d At = calibration_error(A_hat, scene.A);
  const Vector3d x1 = points_in_desired(scene)[0];
  const ConditionReport c = check_conditions(At, gains, Bounds{}, x1.z(), normalise(x1).norm());
  REQUIRE(c.cond_49_sum_true);
  REQUIRE_FALSE(c.cond_49_true);
  SimulationOptions o = converge_options();
  o.measurement = MeasurementMode::oracle;
  const RunResult r = simulate(make_loop_setup(scene, A_hat, gains, o),
                               relative_pose(paper_initial_camera(), scene.desired));
  CHECK(r.status == Status::converged);
  CHECK(r.Vp_increase_ratio <= 1.0);
}

TEST_CASE("with stop_on_convergence = false the run goes to t_max and stays converged",
          "[simulator]") {
  SimulationOptions o = converge_options();
  o.t_max = 20;
  o.stop_on_convergence = false;
  const RunResult r = run_paper(1, o).result;
  CHECK(r.status == Status::converged);
  CHECK(r.t_end == Approx(20.0).epsilon(kOneStep));
  CHECK(r.max_qv_after_conv < kConverged);
}

TEST_CASE("stop rules: timeout, depth, fov, degenerate, numerical", "[simulator]") {
  const Scene scene = paper_scene();
  const RelativePose start = relative_pose(paper_initial_camera(), scene.desired);
  SECTION("timeout") {
    SimulationOptions o;
    o.t_max = 1.0;
    const RunResult r = simulate(make_loop_setup(scene, paper_A_hat(1), Gains{5, 2, 3}, o), start);
    CHECK(r.status == Status::timeout);
    CHECK(std::isnan(r.t_conv));
  }
  SECTION("depth: a target point closer than depth_min_m") {
    SimulationOptions o;
    o.depth_min_m = 3.0;  // the initial z_i are about 2.6 m
    CHECK(simulate(make_loop_setup(scene, paper_A_hat(1), Gains{5, 2, 3}, o), start).status ==
          Status::depth);
  }
  SECTION("fov = fail with a small image") {
    Scene small = scene;
    small.image_width = small.image_height = 110;
    SimulationOptions o;
    o.fov = FovPolicy::fail;
    CHECK(simulate(make_loop_setup(small, paper_A_hat(1), Gains{5, 2, 3}, o), start).status ==
          Status::fov);
    o.fov = FovPolicy::ignore;
    CHECK(simulate(make_loop_setup(small, paper_A_hat(1), Gains{5, 2, 3}, o), start).status ==
          Status::converged);
  }
  SECTION("degenerate (bad_frame = fail) or lost (hold, zero): three collinear target points") {
    Scene bad = scene;
    bad.O[2] = Vector3d(0.05, 0.0, 0);  // on the line through O1, O2: every frame is rejected
    SimulationOptions o;
    o.bad_frame = BadFramePolicy::fail;
    CHECK(simulate(make_loop_setup(bad, paper_A_hat(1), Gains{5, 2, 3}, o), start).status ==
          Status::degenerate);
    for (BadFramePolicy policy : {BadFramePolicy::hold, BadFramePolicy::zero}) {
      o.bad_frame = policy;
      const RunResult r = simulate(make_loop_setup(bad, paper_A_hat(1), Gains{5, 2, 3}, o), start);
      CHECK(r.status == Status::lost);
      CHECK(r.max_rejected_run == o.max_rejected_frames + 1);
      CHECK(r.frames_rejected == static_cast<std::uint64_t>(o.max_rejected_frames + 1));
    }
  }
  SECTION("numerical: NaN in the state") {
    RelativePose nan_pose = start;
    nan_pose.x_f.x() = std::nan("");
    SimulationOptions o;
    CHECK(simulate(make_loop_setup(scene, paper_A_hat(1), Gains{5, 2, 3}, o), nan_pose).status ==
          Status::numerical);
  }
}

TEST_CASE("diverged: gains far too high for the control period make the discrete loop unstable",
          "[simulator]") {
  const Scene scene = paper_scene();
  SimulationOptions o;
  o.dt = 0.05;
  o.measurement = MeasurementMode::oracle;
  const RunResult r = simulate(make_loop_setup(scene, paper_A_hat(1), Gains{5, 200, 300}, o),
                               relative_pose(paper_initial_camera(), scene.desired));
  CHECK((r.status == Status::diverged || r.status == Status::depth));
}

TEST_CASE(
    "pixel noise is a function of (seed, trial, step): same key same run, other key other run",
    "[simulator]") {
  const Scene scene = paper_scene();
  SimulationOptions o;
  o.t_max = 3;
  LoopEffects fx;
  fx.pixel_noise_px = 0.05;
  const RelativePose pose = relative_pose(paper_initial_camera(), scene.desired);
  Trajectory a, b, c;
  simulate(make_loop_setup(scene, paper_A_hat(1), Gains{5, 2, 3}, o, fx, ControllerKind::quaternion,
                           NoiseKey{1, 4}),
           pose, &a);
  simulate(make_loop_setup(scene, paper_A_hat(1), Gains{5, 2, 3}, o, fx, ControllerKind::quaternion,
                           NoiseKey{1, 4}),
           pose, &b);
  simulate(make_loop_setup(scene, paper_A_hat(1), Gains{5, 2, 3}, o, fx, ControllerKind::quaternion,
                           NoiseKey{1, 5}),
           pose, &c);
  CHECK(a.v.back() == b.v.back());
  CHECK(a.v.back() != c.v.back());
}

TEST_CASE("trajectory rows: every k steps, the state before that period's control", "[simulator]") {
  SimulationOptions o;
  o.t_max = 1;
  const PaperRun r = run_paper(1, o, 100);
  REQUIRE(r.trajectory.size() == 11);  // t = 0, 0.1, ..., 1.0
  CHECK(r.trajectory.t[1] == Approx(0.1).epsilon(kOneStep));
  const Vector4d q0 =
      quaternion_from_rotation(relative_pose(paper_initial_camera(), paper_scene().desired).R);
  CHECK((r.trajectory.q[0] - q0).norm() < kMachine);
}

namespace {
bool finite_trajectory(const Trajectory& t) {
  for (std::size_t i = 0; i < t.size(); ++i)
    if (!t.v[i].allFinite() || !t.omega[i].allFinite() || !t.q_hat[i].allFinite()) return false;
  return true;
}
RunResult run_hostile(const RelativePose& pose, SimulationOptions o, Trajectory& tr,
                      std::uint64_t trial = 0, double noise_px = 0) {
  const Scene scene = paper_scene();
  LoopEffects fx;
  fx.pixel_noise_px = noise_px;
  const LoopSetup L = make_loop_setup(scene, paper_A_hat(1), Gains{5, 2, 3}, o, fx,
                                      ControllerKind::quaternion, NoiseKey{3, trial});
  return simulate(L, pose, &tr, 1);
}
}  // namespace

TEST_CASE(
    "numerical robustness: 2 px noise, 179.9 degrees, R_hat = I, edge-on views end in a status, "
    "never NaN",
    "[simulator][robustness]") {
  const Scene scene = paper_scene();
  const RelativePose paper_pose = relative_pose(paper_initial_camera(), scene.desired);
  SimulationOptions o;
  o.t_max = 3;
  Trajectory tr;
  SECTION("pixel noise up to 2 px") {
    for (double sigma : {0.5, 1.0, 2.0})
      for (std::uint64_t trial = 0; trial < 5; ++trial) {
        run_hostile(paper_pose, o, tr, trial, sigma);
        CHECK(finite_trajectory(tr));
      }
  }
  SECTION("a rotation of 179.9 degrees about the ray to the target") {
    const Vector3d ray = points_in_desired(scene)[0].normalized();
    for (double deg : {179.0, 179.9, 179.99, 180.0}) {
      RelativePose pose;
      pose.R = so3_exp(-deg2rad(deg) * ray);
      run_hostile(pose, o, tr);
      CHECK(finite_trajectory(tr));
    }
  }
  SECTION("R_hat at the identity: starting at the desired pose") {
    const RunResult r = run_hostile(RelativePose{}, o, tr);
    CHECK(r.status == Status::converged);
    CHECK(r.t_conv == 0.0);
    CHECK(finite_trajectory(tr));
  }
  SECTION("near-degenerate views: the target plane seen almost edge-on") {
    const Vector3d centre = 0.25 * (points_in_desired(scene)[0] + points_in_desired(scene)[1] +
                                    points_in_desired(scene)[2] + points_in_desired(scene)[3]);
    const Vector3d in_plane = scene.desired.R.col(0);
    for (double deg : {80.0, 89.0, 89.9}) {
      // Orbit the camera about the target's centre so that it sees the plane at a grazing angle.
      RelativePose pose;
      pose.R = so3_exp(deg2rad(deg) * in_plane);
      pose.x_f = centre - pose.R * centre;
      run_hostile(pose, o, tr);
      CHECK(finite_trajectory(tr));
    }
  }
}

// Real-loop effects, each against a hand-checked case.

namespace {
// Oracle mode with A_hat = A: q_hat = q exactly, so what the controller saw is readable.
struct Ideal {
  Scene scene = paper_scene();
  RelativePose pose = relative_pose(paper_initial_camera(), scene.desired);
  Trajectory run(LoopEffects fx, RunResult* result = nullptr, SimulationOptions o = {}) {
    o.measurement = MeasurementMode::oracle;
    o.t_max = 2;
    o.stop_on_convergence = false;
    Trajectory t;
    const RunResult r =
        simulate(make_loop_setup(scene, scene.A, Gains{5, 2, 3}, o, fx), pose, &t, 1);
    if (result) *result = r;
    return t;
  }
};
}  // namespace

TEST_CASE("one frame of latency: the command at frame k is computed from the state at frame k-1",
          "[simulator][effects]") {
  Ideal ideal;
  LoopEffects o;
  o.latency_frames = 1;
  const Trajectory t = ideal.run(o);
  CHECK(t.v[0].norm() == 0.0);  // no image old enough at t = 0: the camera waits
  CHECK(t.omega[0].norm() == 0.0);
  for (std::size_t k = 1; k < 50; ++k) {
    // omega_c = -K_omega q_v (38) with q the true quaternion of the previous step.
    CHECK((t.omega[k] - (-5.0 * t.q[k - 1].tail<3>())).norm() < kMachine);
    CHECK((t.q_hat[k] - t.q[k - 1]).norm() < kMachine);
  }
}

TEST_CASE("frame rate: a 50 Hz camera at dt = 1 ms holds each command for 20 control periods",
          "[simulator][effects]") {
  Ideal ideal;
  LoopEffects o;
  o.frame_rate_hz = 50;
  const Trajectory t = ideal.run(o);
  for (std::size_t k = 1; k < 200; ++k) {
    if (k % 20 == 0) {
      CHECK(t.omega[k] != t.omega[k - 1]);  // a new frame
      CHECK((t.omega[k] - (-5.0 * t.q[k].tail<3>())).norm() < kMachine);
    } else {
      CHECK(t.omega[k] == t.omega[k - 1]);  // held
      CHECK(t.v[k] == t.v[k - 1]);
    }
  }
}

TEST_CASE("saturation: |v| and |omega| never exceed their limits and the twist keeps its direction",
          "[simulator][effects]") {
  Ideal ideal;
  LoopEffects o;
  o.v_max = 0.05;
  o.omega_max = 0.2;
  const Trajectory sat = ideal.run(o);
  const Trajectory free = ideal.run(LoopEffects{});
  bool saturated = false;
  for (std::size_t k = 0; k < sat.size(); ++k) {
    CHECK(sat.v[k].norm() <= 0.05 * (1 + kSaturation));
    CHECK(sat.omega[k].norm() <= 0.2 * (1 + kSaturation));
    saturated = saturated || sat.omega[k].norm() > 0.2 * (1 - kEstimate) ||
                sat.v[k].norm() > 0.05 * (1 - kEstimate);
  }
  CHECK(saturated);
  // At t = 0 both runs see the same state: the saturated command is the free one scaled.
  const double scale = sat.omega[0].norm() / free.omega[0].norm();
  CHECK((sat.v[0] - scale * free.v[0]).norm() < kMachine);
}

TEST_CASE("a zero extrinsic error reproduces the ideal run bit for bit - a nonzero one changes it",
          "[simulator][effects]") {
  Ideal ideal;
  RunResult a, b;
  const Trajectory base = ideal.run(LoopEffects{}, &a);
  LoopEffects zero;
  zero.extrinsic_R = Matrix3d::Identity();
  zero.extrinsic_t = Vector3d::Zero();
  const Trajectory same = ideal.run(zero, &b);
  REQUIRE(base.size() == same.size());
  for (std::size_t k = 0; k < base.size(); ++k) {
    CHECK(base.q[k] == same.q[k]);
    CHECK(base.e[k] == same.e[k]);
  }
  LoopEffects rotated;
  rotated.extrinsic_R = so3_exp(deg2rad(2) * Vector3d(1, 1, 0).normalized());
  const Trajectory other = ideal.run(rotated);
  CHECK(other.q.back() != base.q.back());
  // The twist transform: w = R_e w_c, v = R_e v_c + t_e x w.
  LoopEffects lever;
  lever.extrinsic_t = Vector3d(0.1, 0, 0);
  const Scene scene = paper_scene();
  const LoopSetup L = make_loop_setup(scene, scene.A, Gains{5, 2, 3}, SimulationOptions{}, lever);
  LoopState s = initial_state(L, ideal.pose);
  s.v = Vector3d(0.1, 0.2, 0.3);
  s.omega = Vector3d(0.0, 0.0, 1.0);
  LoopState expected = s;
  advance(L, s);
  pose_update_zoh(expected.R, expected.x_f,
                  Vector3d(0.1, 0.2, 0.3) + Vector3d(0.1, 0, 0).cross(Vector3d(0, 0, 1)),
                  Vector3d(0, 0, 1), L.options.dt);
  CHECK((s.x_f - expected.x_f).norm() < kMachine);
}

TEST_CASE("pixel quantization: the controller sees whole pixels", "[simulator][effects]") {
  const Scene scene = paper_scene();
  SimulationOptions o;
  o.pixel_quantization = true;
  // A frame of latency keeps the delivered pixels in the ring (without latency the loop
  // measures them at once and keeps none): frame 0 is measured at step 1.
  LoopEffects fx;
  fx.latency_frames = 1;
  const LoopSetup L = make_loop_setup(scene, paper_A_hat(1), Gains{5, 2, 3}, o, fx);
  LoopState s = initial_state(L, relative_pose(paper_initial_camera(), scene.desired));
  REQUIRE_FALSE(observe(L, s).has_value());
  advance(L, s);  // (with the zero command of the wait)
  REQUIRE_FALSE(observe(L, s).has_value());
  for (int i = 0; i < 4; ++i) {
    CHECK(s.frames[0].p[i].x() == std::round(s.frames[0].p[i].x()));
    CHECK(s.frames[0].p_v[i].y() == std::round(s.frames[0].p_v[i].y()));
  }
  // The command is the one measured from the rounded pixels.
  const Measurement m = measure_image(L.view, s.frames[0].p, s.frames[0].p_v);
  CHECK((s.v -
         linear_velocity(L.gains, translation_error_estimate(m.z_ratio, m.m_hat_1, m.m_hat_1_star)))
            .norm() < kMachine);
}

TEST_CASE(
    "(6) pixels_measured is what the camera delivered (lens, noise, rounding), pixels the "
    "pinhole projection, NaN rows where no frame was taken",
    "[simulator][effects][trajectory]") {
  const Scene scene = paper_scene();
  SimulationOptions o;
  o.t_max = 0.2;
  const RelativePose start = relative_pose(paper_initial_camera(), scene.desired);
  auto run = [&](const LoopEffects& fx, const SimulationOptions& opt) {
    const LoopSetup L = make_loop_setup(scene, paper_A_hat(1), Gains{5, 2, 3}, opt, fx);
    Trajectory tr;
    simulate(L, start, &tr, 1);
    return tr;
  };
  // No lens, noise or rounding: the delivered pixels are the true ones, bit for bit, each step.
  const Trajectory ideal = run(LoopEffects{}, o);
  REQUIRE(ideal.pixels_measured.size() == ideal.size());
  for (std::size_t j = 0; j < ideal.size(); ++j) {
    REQUIRE(ideal.pixels_measured[j].size() == 4);
    for (int i = 0; i < 4; ++i) CHECK(ideal.pixels_measured[j][i] == ideal.pixels[j][i]);
  }
  // A barrel lens k1 = -0.35 (not corrected): at t = 0 (the same pose) `pixels` do not move and
  // the delivered ones are the lens's image of them, distort_pixel with the true A.
  LoopEffects lens;
  lens.lens.k1 = -0.35;
  const Trajectory bent = run(lens, o);
  double moved = 0;
  for (int i = 0; i < 4; ++i) {
    CHECK(bent.pixels[0][i] == ideal.pixels[0][i]);
    const Vector3d pinhole(bent.pixels[0][i].x(), bent.pixels[0][i].y(), 1.0);
    const Vector3d seen = distort_pixel(scene.A, lens.lens, pinhole);
    CHECK((bent.pixels_measured[0][i] - seen.head<2>()).norm() < kMachine * seen.norm());
    moved = std::max(moved, (bent.pixels_measured[0][i] - bent.pixels[0][i]).norm());
  }
  CHECK(moved > kPrintedPixel);  // visibly moved: beyond the paper's printed precision
  // Noise and rounding: whole delivered pixels away from the true ones; a 50 Hz camera at
  // dt = 1 ms takes a frame every 20 steps, the rows between have none (NaN in the file).
  SimulationOptions q = o;
  q.pixel_quantization = true;
  LoopEffects noisy;
  noisy.pixel_noise_px = 0.5;
  noisy.frame_rate_hz = 50;
  const Trajectory framed = run(noisy, q);
  int frames = 0;
  for (std::size_t j = 0; j < framed.size(); ++j) {
    const auto k = static_cast<std::uint64_t>(std::llround(framed.t[j] / q.dt));
    if (k % 20 != 0) {
      CHECK(framed.pixels_measured[j].empty());
      continue;
    }
    ++frames;
    REQUIRE(framed.pixels_measured[j].size() == 4);
    for (int i = 0; i < 4; ++i) {
      const Eigen::Vector2d x = framed.pixels_measured[j][i];
      CHECK(x == x.array().round().matrix());
      CHECK(x != framed.pixels[j][i]);
    }
  }
  CHECK(frames == 1 + static_cast<int>(std::llround(o.t_max / o.dt)) / 20);
}

// The pieces of a step, at hand-made states.

TEST_CASE("(50) V at a hand-computed state, and Remark 1's form on the minus branch",
          "[simulator][lyapunov]") {
  // q = [cos 30 deg, sin 30 deg (0, 0, 1)], e = (0.1, -0.2, 0.2): ||q_v||^2 = 1/4,
  // (1 - q0)^2 = (1 - sqrt(3)/2)^2, ||e||^2 = 0.09.
  const Vector4d q(std::sqrt(3.0) / 2, 0, 0, 0.5);
  const Vector3d e(0.1, -0.2, 0.2);
  const double one_q0 = 1 - std::sqrt(3.0) / 2;
  CHECK(lyapunov_V(q, e, Branch::plus) == Approx(0.25 + one_q0 * one_q0 + 0.09).epsilon(kMachine));
  // Remark 1: on the minus branch the minimum is q0 = -1: (1 + q0)^2.
  const double one_plus = 1 + std::sqrt(3.0) / 2;
  CHECK(lyapunov_V(q, e, Branch::minus) ==
        Approx(0.25 + one_plus * one_plus + 0.09).epsilon(kMachine));
  CHECK(lyapunov_V(Vector4d(1, 0, 0, 0), Vector3d::Zero(), Branch::plus) == 0.0);
  CHECK(lyapunov_V(Vector4d(-1, 0, 0, 0), Vector3d::Zero(), Branch::minus) == 0.0);
}

TEST_CASE(
    "pixel corruption: noise from (seed, trial, step), rounding after it, nothing without either",
    "[simulator][noise]") {
  PixelSet p(4), p_v(4);
  for (int i = 0; i < 4; ++i) {
    p[i] = Vector3d(10.3 + i, 20.6 - i, 1);
    p_v[i] = Vector3d(-5.5 + i, 7.25 * i, 1);
  }
  PixelSet a = p, av = p_v;
  corrupt_pixels(a, av, 0.0, false, NoiseKey{1, 2}, 7);
  for (int i = 0; i < 4; ++i) {
    CHECK(a[i] == p[i]);
    CHECK(av[i] == p_v[i]);
  }
  corrupt_pixels(a, av, 0.5, false, NoiseKey{1, 2}, 7);
  const auto n0 = normal4(1, 2, Stream::kPixelNoise, 7 * 4 + 0);  // draw 0: target pixels 0 and 1
  CHECK(a[0].x() == p[0].x() + 0.5 * n0[0]);
  CHECK(a[1].y() == p[1].y() + 0.5 * n0[3]);
  const auto n3 =
      normal4(1, 2, Stream::kPixelNoise, 7 * 4 + 3);  // draw 3: vanishing pixels 2 and 3
  CHECK(av[3].x() == p_v[3].x() + 0.5 * n3[2]);
  CHECK(a[2].z() == 1.0);  // the homogeneous coordinate is never touched
  PixelSet r = p, rv = p_v;
  corrupt_pixels(r, rv, 0.0, true, NoiseKey{}, 0);
  CHECK(r[0].x() == 10.0);
  CHECK(r[0].y() == 21.0);
  CHECK(rv[0].x() == -6.0);  // round half away from zero
}

TEST_CASE(
    "branch choice: resolved takes u_+, continuity keeps u_hat continuous against the last "
    "resolvable axis",
    "[simulator][sign]") {
  QuaternionEstimate qh;
  qh.u_plus = Vector3d(0, 0, 1);
  qh.sign_strength = 1.0;
  Vector3d u_prev = Vector3d::Zero();
  CHECK(choose_axis(qh, SignPolicy::resolved, Branch::minus, true, u_prev) ==
        qh.u_plus);  // the branch is ignored
  // continuity, minus: -u_+ at t = 0, then continuous while u_+ flips.
  u_prev.setZero();
  CHECK(choose_axis(qh, SignPolicy::continuity, Branch::minus, true, u_prev) == Vector3d(0, 0, -1));
  QuaternionEstimate flipped = qh;
  flipped.u_plus = Vector3d(0, 0.1, -1).normalized();
  CHECK(choose_axis(flipped, SignPolicy::continuity, Branch::minus, false, u_prev).z() < 0);
  // An unresolvable axis (theta near 0) is followed for continuity but does not become the
  // reference.
  QuaternionEstimate noise;
  noise.u_plus = Vector3d(1, 0, 0);
  noise.sign_strength = 0.0;
  const Vector3d before = u_prev;
  choose_axis(noise, SignPolicy::continuity, Branch::minus, false, u_prev);
  CHECK(u_prev == before);
}

TEST_CASE(
    "the control commands: (38) for the quaternion law, theta_hat u_hat for [21], (41) for both",
    "[simulator][controller]") {
  QuaternionEstimate qh;
  qh.q0 = std::cos(0.6);
  qh.half_chord = std::sin(0.6);  // theta = 1.2
  const Vector3d u(0, 1, 0);
  const Gains g{2, 1, 1};
  Measurement m;
  m.R_hat = so3_exp(-1.2 * u);
  m.z_ratio = 1.5;
  m.m_hat_1 = Vector3d(0.1, 0.2, 1);
  m.m_hat_1_star = Vector3d(0.0, 0.1, 1);
  const ControlInput in{m, qh, u, g, 0.0};
  const Vector3d v = 2 * (1.5 * m.m_hat_1 - m.m_hat_1_star);  // (41), (42)
  for (ControllerKind c : {ControllerKind::quaternion, ControllerKind::calibrated_quaternion}) {
    const Twist t = control_commands(control_law(c), in);
    CHECK((t.omega - (-2 * std::sin(0.6) * u)).norm() < kMachine);
    CHECK((t.v - v).norm() < kMachine);
  }
  CHECK((control_commands(control_law(ControllerKind::axis_angle), in).omega - (-2 * 1.2 * u))
            .norm() < kMachine);
  // theta u extracted from R_hat = exp(-1.2 [u]x): the same command.
  CHECK(
      (control_commands(control_law(ControllerKind::axis_angle_thetau), in).omega - (-2 * 1.2 * u))
          .norm() < kEstimate);
}

TEST_CASE("the decay rate of V: the slope of -ln V over the last quarter, in constant memory",
          "[simulator][decay]") {
  constexpr double dt = 0.001;
  for (std::uint64_t n : {std::uint64_t{1000}, std::uint64_t{DecayFit::kCapacity} + 1,
                          std::uint64_t{5} * DecayFit::kCapacity}) {
    DecayFit fit;
    fit.start(n);
    // ln V = 2 - 0.7 t for the first three quarters, then 1 - 1.5 t: the fit sees only the latter.
    for (std::uint64_t k = 0; k < n; ++k) {
      const double t = static_cast<double>(k) * dt;
      fit.add(std::exp(k < n - n / 4 ? 2 - 0.7 * t : 1 - 1.5 * t));
    }
    INFO("samples " << n);
    CHECK(fit.fit(dt).rate == Approx(1.5).epsilon(kEstimate));
  }
  DecayFit one;
  one.start(1);
  one.add(1.0);
  CHECK(std::isnan(one.fit(dt).rate));
}

// A real measurement loop (SPEC §3): bad frames, no false resting point, practical convergence.

TEST_CASE("bad frames: each rejection rule on a hand-made frame", "[simulator][bad-frames]") {
  SimulationOptions o;  // degenerate_tol 1e-9, depth_ratio_max 10, similarity_tol 0.5
  Measurement good;
  good.R_hat = so3_exp(Vector3d(0.1, -0.2, 0.3));
  good.z_ratio = 1.2;
  good.conditioning = 0.3;
  CHECK_FALSE(check_frame(good, o).has_value());
  Measurement m = good;
  m.conditioning = 1e-12;  // three points collinear
  CHECK(check_frame(m, o) == Rejection::degenerate);
  m = good;
  m.z_ratio = -0.5;  // the target behind the camera
  CHECK(check_frame(m, o) == Rejection::depth_ratio);
  m.z_ratio = 11;  // beyond the plausible range [1/10, 10]
  CHECK(check_frame(m, o) == Rejection::depth_ratio);
  m.z_ratio = 0.099;
  CHECK(check_frame(m, o) == Rejection::depth_ratio);
  m.z_ratio = 9.9;
  CHECK_FALSE(check_frame(m, o).has_value());
  m = good;
  m.R_hat(0, 1) = std::nan("");
  CHECK(check_frame(m, o) == Rejection::not_finite);
  // Not similar to any rotation: real eigenvalues 2, 1, 1/2 (det 1, c2 = tr = 3.5 > 3) ...
  m = good;
  m.R_hat = Eigen::Vector3d(2, 1, 0.5).asDiagonal();
  CHECK(similarity_defect(m.R_hat) == Approx(0.5).epsilon(kMachine));
  o.similarity_tol = 0.4;
  CHECK(check_frame(m, o) == Rejection::not_similar);
  // ... and a complex pair off the unit circle: 1.5 Rot(90 deg) with the real eigenvalue 1/2.25
  // (det 1): tr = 0.444, c2 = 2.25, a defect of 1.81.
  Matrix3d S;
  S << 0, -1.5, 0, 1.5, 0, 0, 0, 0, 1 / 2.25;
  m.R_hat = S;
  CHECK(similarity_defect(S) == Approx(2.25 - 1 / 2.25).epsilon(kMachine));
  CHECK(check_frame(m, o) == Rejection::not_similar);
  // An exact R_hat = A~ R A~^-1 has no defect.
  const Matrix3d At = calibration_error(paper_A_hat(3), paper_scene().A);
  CHECK(similarity_defect(At * good.R_hat * At.inverse()) < kEstimate);
}

TEST_CASE("no false resting point: from 113 degrees with pixel rounding the camera does not freeze",
          "[simulator][bad-frames]") {
  // The paper's simulation 1 starts 113.3 deg from the goal. With measured pixels rounded to
  // whole pixels, c2(R_hat - I) is often negative while tr R_hat < 3 on this tiny target; with the
  // clamp alone ||q_hat_v|| was 0 and the camera stayed 112 deg from the goal for the whole run.
  const Scene scene = paper_scene();
  SimulationOptions o;
  o.pixel_quantization = true;
  o.t_max = 30;
  o.stop_on_convergence = false;
  const Vector3d g = paper_gains(1);
  const RunResult r = simulate(make_loop_setup(scene, paper_A_hat(1), Gains{g(0), g(1), g(2)}, o),
                               relative_pose(paper_initial_camera(), scene.desired));
  const double start = std::sin(deg2rad(113.3) / 2), frozen = std::sin(deg2rad(112.0) / 2);
  INFO("final ||q_v|| " << r.final_qv_norm << " (start " << start << ")");
  CHECK(r.final_qv_norm < 0.5 * frozen);  // it turned most of the way back
}

TEST_CASE("the quaternion estimate of a noisy R_hat is a unit quaternion from the trace",
          "[estimator][bad-frames]") {
  // A rotation by 112 deg, perturbed so that c2(R_hat - I) < 0 although tr R_hat < 3.
  const Matrix3d R = so3_exp(deg2rad(112) * Vector3d(0, 0.6, 0.8));
  Matrix3d E;
  E << 0, 0.9, 0, -0.9, 0, 0, 0, 0, 0;  // a shear: c2(R + E) - tr(R + E) = 0.81
  Matrix3d R_hat = R + E;
  R_hat /= std::cbrt(R_hat.determinant());
  const QuaternionEstimate q = estimate_quaternion(R_hat);
  CHECK(q.half_chord > 0.5);  // a rotation command far from the goal
  CHECK(q.q0 * q.q0 + q.half_chord * q.half_chord == Approx(1.0).epsilon(kMachine));
}

TEST_CASE("steady-state statistics on a hand-made trajectory", "[simulator][practical]") {
  SteadyWindow w;
  w.start(100);
  // 100 frames: angle k / 10 deg, e = (0.01 k, 0, 0) for k even and (-0.01 k, 0, 0) for k odd,
  // pixel error^2 = 4 px^2, position 2 k mm; frames k >= 90 outside the ball.
  for (int k = 0; k < 100; ++k)
    w.add(k / 10.0, Vector3d((k % 2 ? -0.01 : 0.01) * k, 0, 0), 4.0, 2.0 * k, k < 90);
  const SteadyStats st = w.stats();
  double a2 = 0, e2 = 0;
  for (int k = 0; k < 100; ++k) {
    a2 += (k / 10.0) * (k / 10.0);
    e2 += (0.01 * k) * (0.01 * k);
  }
  CHECK(st.angle_deg_rms == Approx(std::sqrt(a2 / 100)).epsilon(kMachine));
  CHECK(st.e_rms == Approx(std::sqrt(e2 / 100)).epsilon(kMachine));
  CHECK(st.angle_deg_p95 ==
        Approx(9.4).epsilon(kMachine));  // the 95th of 100 sorted values: k = 94
  CHECK(st.e_p95 == Approx(0.94).epsilon(kMachine));
  CHECK(st.position_mm_p95 == Approx(188).epsilon(kMachine));
  CHECK(st.e_bias ==
        Approx(0.005).epsilon(kMachine));  // the mean of the alternating signs: -0.5 / 100
  CHECK(st.pixel_rms == Approx(2.0).epsilon(kMachine));
  CHECK(st.frac_inside == Approx(0.9).epsilon(kMachine));
  // A window longer than the buffer: RMS and bias stay exact, the p95 over every stride-th frame.
  SteadyWindow big;
  const std::uint64_t n = 3 * SteadyWindow::kCapacity;
  big.start(n);
  for (std::uint64_t k = 0; k < n; ++k)
    big.add(static_cast<double>(k % 1000), Vector3d::Zero(), 0, 0, true);
  const SteadyStats sb = big.stats();
  CHECK(sb.angle_deg_p95 == Approx(949).margin(kPercentileStride));  // 95% of 0..999
}

TEST_CASE(
    "practical convergence: runs to t_max, converged when the ball holds over the steady window",
    "[simulator][practical]") {
  const Scene scene = lab_scene();
  SimulationOptions o;
  o.convergence = Convergence::practical;
  o.t_max = 6;
  o.steady_window_s = 2;
  o.tol_qv = 0.01;
  o.tol_e = 0.01;
  o.stop_on_convergence = true;  // ignored in practical mode
  RelativePose pose;
  pose.R = so3_exp(deg2rad(20) * Vector3d::UnitZ());
  const LoopSetup L = make_loop_setup(scene, scene.A, Gains{5, 2, 3}, o);
  Trajectory tr;
  const RunResult r = simulate(L, pose, &tr, 1);
  CHECK(r.status == Status::converged);
  CHECK(r.t_end == Approx(6.0).epsilon(kOneStep));
  REQUIRE(std::isfinite(r.t_settle));
  CHECK(r.t_conv == r.t_settle);
  // t_settle is the first step from which ||q_v|| < 0.01 and ||e|| < 0.01 hold to the end.
  const auto k = static_cast<std::size_t>(std::llround(r.t_settle / o.dt));
  CHECK(tr.q[k].tail<3>().norm() < 0.01);
  CHECK_FALSE((tr.q[k - 1].tail<3>().norm() < 0.01 && tr.e[k - 1].norm() < 0.01));
  CHECK(r.steady.frac_inside == 1.0);
  CHECK(r.steady.angle_deg_p95 < rad2deg(2 * std::asin(0.01)));
  // A window that the state does not reach: a timeout, t_conv NaN.
  o.t_max = 0.5;
  o.steady_window_s = 0.2;
  const RunResult late = simulate(make_loop_setup(scene, scene.A, Gains{5, 2, 3}, o), pose);
  CHECK(late.status == Status::timeout);
  CHECK(std::isnan(late.t_conv));
  CHECK(late.steady.frac_inside == 0.0);
}

TEST_CASE(
    "tolerances in physical units: tol_angle_deg bounds the true angle, tol_pixel_px the largest "
    "pixel error",
    "[simulator][practical]") {
  const Scene scene = lab_scene();
  SimulationOptions o;
  o.measurement = MeasurementMode::oracle;
  o.t_max = 10;
  o.dwell_s = 0.2;
  o.tol_angle_deg = 0.5;
  o.tol_pixel_px = 1.0;
  RelativePose pose;
  pose.R = so3_exp(deg2rad(25) * Vector3d(0.1, 0, 1).normalized());
  pose.x_f = Vector3d(0.05, 0, 0.05);
  const LoopSetup L = make_loop_setup(scene, scene.A, Gains{5, 2, 3}, o);
  Trajectory tr;
  const RunResult r = simulate(L, pose, &tr, 1);
  REQUIRE(r.status == Status::converged);
  const auto k = static_cast<std::size_t>(std::llround(r.t_conv / o.dt));
  double max_px = 0;
  for (int i = 0; i < 4; ++i)
    max_px = std::max(max_px, (tr.pixels[k][i] - L.p_star[i].head<2>()).norm());
  CHECK(max_px < 1.0);
  CHECK(rad2deg(2 * std::asin(tr.q[k].tail<3>().norm())) < 0.5);
  // One step earlier one of the two did not hold.
  double prev_px = 0;
  for (int i = 0; i < 4; ++i)
    prev_px = std::max(prev_px, (tr.pixels[k - 1][i] - L.p_star[i].head<2>()).norm());
  CHECK((prev_px >= 1.0 || rad2deg(2 * std::asin(tr.q[k - 1].tail<3>().norm())) >= 0.5));
}

TEST_CASE("sqrt_threshold: sqrt(s) < b exactly when s < sqrt_threshold(b)", "[simulator]") {
  // The loop's tests on norms are made on squares against this threshold: the same decision
  // for every s, in particular at the few doubles around b^2 where the rounding of the root
  // decides.
  constexpr double kInf = std::numeric_limits<double>::infinity();
  std::mt19937_64 rng(18);
  std::uniform_real_distribution<double> log10b(-160, 150);
  std::vector<double> bounds = {1e-6, 1e-5, 0.01, 1.0, 2.0, 3.0, 1e3, 0.0, -1.0};
  for (int i = 0; i < 2000; ++i) bounds.push_back(std::pow(10.0, log10b(rng)));
  for (const double b : bounds) {
    const double x = sqrt_threshold(b);
    double s = std::max(0.0, b * b);
    for (int j = 0; j < 40; ++j) s = std::nextafter(s, 0.0);
    for (int j = 0; j < 80; ++j, s = std::nextafter(s, kInf))
      REQUIRE((std::sqrt(s) < b) == (s < x));
    CHECK((std::sqrt(kInf) < b) == (kInf < x));
    CHECK((std::sqrt(0.0) < b) == (0.0 < x));
  }
  const double nan = std::numeric_limits<double>::quiet_NaN();
  CHECK_FALSE(nan < sqrt_threshold(1.0));  // a NaN norm passes no test, as before
  CHECK_FALSE(1.0 < sqrt_threshold(nan));
  CHECK(1e300 < sqrt_threshold(1e160));  // b^2 overflows: every finite s is below
}

TEST_CASE("true_angle_bracket: the ball's angle test by (25) without the asin, the same decision",
          "[simulator]") {
  // Every double from 1000 below the bracket's lower bound to 1000 above its upper one (the
  // whole window in which the asin decides, and both edges), and random ||q_v||^2 in [0, 2]:
  // the bracket's decision is true_angle_deg(qv2) < tol's. The window holds the angle's own
  // crossing and is narrow (the asin is rarely taken).
  constexpr double kInf = std::numeric_limits<double>::infinity();
  constexpr double kWindowRelative = 1e-11;  // (above - below) / below: ~2e-12 by construction
  std::mt19937_64 rng(31);
  std::uniform_real_distribution<double> log10tol(-6, std::log10(kAngleBracketMaxDeg));
  std::uniform_real_distribution<double> q01(0, 2);
  std::vector<double> tols = {1e-6, 0.01, 0.5, 1, 2, 10, 45, 60, 79.999, kAngleBracketMaxDeg};
  for (int i = 0; i < 50; ++i) tols.push_back(std::pow(10.0, log10tol(rng)));
  for (const double tol : tols) {
    const AngleBracket b = true_angle_bracket(tol);
    REQUIRE(0 < b.below);  // (normal bounds here: they coincide only below tol ~1e-150)
    REQUIRE(b.below < b.above);
    CHECK((b.above - b.below) / b.below < kWindowRelative);
    CHECK(true_angle_deg(b.below) < tol);
    CHECK_FALSE(true_angle_deg(b.above) < tol);
    double q = b.below;
    for (int j = 0; j < 1000; ++j) q = std::nextafter(q, 0.0);
    const double end = [&] {
      double x = b.above;
      for (int j = 0; j < 1000; ++j) x = std::nextafter(x, kInf);
      return x;
    }();
    for (; q <= end; q = std::nextafter(q, kInf))
      REQUIRE(true_angle_below(b, q, tol) == (true_angle_deg(q) < tol));
    for (int j = 0; j < 200; ++j) {
      const double r = q01(rng);
      REQUIRE(true_angle_below(b, r, tol) == (true_angle_deg(r) < tol));
    }
    REQUIRE(true_angle_below(b, 0.0, tol));
  }
  // Outside (0, kAngleBracketMaxDeg] the angle decides everything.
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (const double tol :
       {0.0, -1.0, std::nextafter(kAngleBracketMaxDeg, kInf), 120.0, kInf, nan}) {
    const AngleBracket b = true_angle_bracket(tol);
    CHECK(b.below == 0.0);
    CHECK(b.above == kInf);
  }
  // A NaN norm: neither bound decides, and its angle, 180 (std::min(1, NaN) is 1), fails the
  // test, as before.
  const AngleBracket b = true_angle_bracket(1.0);
  CHECK_FALSE(true_angle_below(b, nan, 1.0));
}

TEST_CASE(
    "(6) the paper's 4 + 4 projected in pairs: the pixels and the command of the "
    "point-by-point projection, to the bit",
    "[simulator]") {
  // observe() projects the paper's four target points and four vanishing points with their
  // divisions two to an instruction; the reference here is the general loop's expression,
  // point by point (Eigen's product, then h / h.z), measured with measure_image and turned
  // into the command with (38), (41).
  const Scene scene = paper_scene();
  SimulationOptions o;
  const LoopSetup L = make_loop_setup(scene, paper_A_hat(1), Gains{5, 2, 3}, o);
  const RelativePose start = relative_pose(paper_initial_camera(), scene.desired);
  std::mt19937_64 rng(6);
  std::normal_distribution<double> n(0.0, 1.0);
  int compared = 0;
  for (int trial = 0; trial < 500; ++trial) {
    LoopState s = initial_state(L, start);
    s.R = so3_exp(0.3 * Vector3d(n(rng), n(rng), n(rng))) * start.R;
    s.x_f = start.x_f + 0.2 * Vector3d(n(rng), n(rng), n(rng));
    const std::optional<Status> st = observe(L, s);
    PixelSet p(4), p_v(4);
    bool front = true;
    for (int i = 0; i < 4 && front; ++i) {
      Vector3d h = L.A * s.x_f;
      h.noalias() += (L.A * s.R) * L.x_star[i];
      front = h.z() > o.depth_min_m;
      if (!front) break;
      p[i] = h / h.z();
      REQUIRE(s.pixels[i] == p[i].head<2>());
      p_v[i] = (L.A * s.R) * L.m_v_star[i];
      p_v[i] /= p_v[i].z();
    }
    if (!front) {
      CHECK(st == Status::depth);
      continue;
    }
    if (st) continue;  // (fov and the like: nothing measured)
    const Measurement m = measure_image(L.view, p, p_v);
    if (check_frame(m, o)) continue;
    const QuaternionEstimate qh = estimate_quaternion(m.R_hat);
    CHECK(s.omega == angular_velocity(L.gains, qh.half_chord * qh.u_plus));
    CHECK(s.v == linear_velocity(L.gains,
                                 translation_error_estimate(m.z_ratio, m.m_hat_1, m.m_hat_1_star)));
    ++compared;
  }
  CHECK(compared > 100);
}

TEST_CASE("sqrt_at_most: sqrt(s) <= b exactly when s <= sqrt_at_most(b)", "[simulator]") {
  // observe()'s ||e|| <= diverge_e on squares, an infinite bound included (sqrt(inf) <= inf).
  constexpr double kInf = std::numeric_limits<double>::infinity();
  std::mt19937_64 rng(19);
  std::uniform_real_distribution<double> log10b(-160, 155);
  std::vector<double> bounds = {
      1e3, 1.0, 0.0, -1.0, kInf, -kInf, 1.3407807929942596e154, std::numeric_limits<double>::max()};
  for (int i = 0; i < 2000; ++i) bounds.push_back(std::pow(10.0, log10b(rng)));
  for (const double b : bounds) {
    const double x = sqrt_at_most(b);
    double s = std::isfinite(b * b) ? std::max(0.0, b * b) : std::numeric_limits<double>::max();
    for (int j = 0; j < 40; ++j) s = std::nextafter(s, 0.0);
    for (int j = 0; j < 80 && std::isfinite(s); ++j, s = std::nextafter(s, kInf))
      REQUIRE((std::sqrt(s) <= b) == (s <= x));
    CHECK((std::sqrt(kInf) <= b) == (kInf <= x));
    CHECK((std::sqrt(0.0) <= b) == (0.0 <= x));
  }
  CHECK_FALSE(std::numeric_limits<double>::quiet_NaN() <= sqrt_at_most(1.0));
}

TEST_CASE("a vanishing point at infinity: the 1-norm certificate decides as the test itself",
          "[simulator]") {
  // detail::at_infinity_of skips ||w|| where |w_z| > 2e-12 ||w||_1; the reference is the
  // test |w_z| <= 1e-12 ||w||, over magnitudes from the subnormal to beyond sqrt(DBL_MAX)
  // (where ||w||^2 overflows and the certificate must not be trusted) and at the threshold.
  std::mt19937_64 rng(20);
  std::uniform_real_distribution<double> log10m(-320, 307), u(-1, 1), log10z(-16, 0);
  const auto reference = [](const Vector3d& w) { return !(std::abs(w.z()) > 1e-12 * w.norm()); };
  int at_infinity = 0;
  for (int i = 0; i < 200000; ++i) {
    const double m = std::pow(10.0, log10m(rng));
    const Vector3d w(m * u(rng), m * u(rng), m * u(rng) * std::pow(10.0, log10z(rng)));
    REQUIRE(detail::at_infinity_of(w) == reference(w));
    at_infinity += reference(w);
  }
  CHECK(at_infinity > 1000);  // both outcomes are exercised
  for (const Vector3d& w : {Vector3d(0, 0, 1e200), Vector3d(1e3, 1e3, 2e154), Vector3d(0, 0, 0),
                            Vector3d(1, 0, 1e-12), Vector3d(1, 0, std::nextafter(1e-12, 1.0))})
    CHECK(detail::at_infinity_of(w) == reference(w));
}

namespace {
// A pure translation with A~ = I (oracle): q_v stays 0 and e(k) = (1 - g)^k e(0), g = K dt / z1*
// ((43) with omega = 0, v held over each period).
struct TranslationRun {
  LoopSetup L;
  RelativePose pose;
  double g = 0;
};
TranslationRun translation_run(double k_v, double t_max) {
  const Scene scene = paper_scene();
  SimulationOptions o = converge_options();
  o.measurement = MeasurementMode::oracle;
  o.t_max = t_max;
  o.stop_on_convergence = false;
  TranslationRun t{make_loop_setup(scene, scene.A, Gains{2, 0.5 * k_v, 0.5 * k_v}, o), {}, 0};
  t.pose.R = Matrix3d::Identity();
  const Vector3d e0(0.05, -0.03, 0.1);
  t.pose.x_f = t.L.z1_star * (e0 + t.L.m1_star) - t.L.x_star[t.L.reg];
  t.g = k_v * o.dt / t.L.z1_star;
  return t;
}
}  // namespace

TEST_CASE(
    "t_settle_2pct: a pure translation with A~ = I leaves the 2 % band of ||e(0)|| for the last "
    "time at the first k with (1 - K dt / z1*)^k <= 0.02 ((43), (41))",
    "[simulator][settling]") {
  const TranslationRun t = translation_run(3.0, 30.0);
  int k = 0;
  double ratio = 1;
  while (ratio > kSettleBand) {
    ratio *= 1 - t.g;
    ++k;
  }
  // Away from the band's edge, so that rounding cannot move the step.
  REQUIRE(std::abs(ratio / kSettleBand - 1) > kOneStep);
  REQUIRE(std::abs(ratio / (1 - t.g) / kSettleBand - 1) > kOneStep);
  const RunResult r = simulate(t.L, t.pose);
  CHECK(r.status == Status::converged);
  CHECK(r.t_settle_2pct == Approx(k * t.L.options.dt).epsilon(kOneStep));
  CHECK(r.t_settle_2pct < r.t_conv);  // the 2 % band is reached long before the 1e-5 ball
  CHECK_FALSE(r.censored);
  // The same run stopped before it: it ends outside the band, NaN; a timeout with V decaying at
  // 2 K / z1* > 1 / t_max: censored.
  const RunResult early = simulate(translation_run(3.0, 0.5 * k * t.L.options.dt).L, t.pose);
  CHECK(early.status == Status::timeout);
  CHECK(std::isnan(early.t_settle_2pct));
  CHECK(early.decay_rate > still_decaying_rate(early.t_end));
  CHECK(early.censored);
}

TEST_CASE(
    "(46) censored: a timeout with V still decaying is censored, a stuck one is not - still "
    "decaying is relative to the horizon (decay_rate t_max > 1)",
    "[simulator][settling]") {
  for (double t_max : {5.0, 20.0, 800.0}) {
    const double rate = still_decaying_rate(t_max);
    CHECK(rate * t_max == Approx(kStillDecayingFolds).epsilon(kOneTinyStep));
    CHECK(is_censored(Status::timeout, 2 * rate, t_max, 0.0));
    CHECK_FALSE(is_censored(Status::timeout, 0.5 * rate, t_max, 0.0));
    CHECK_FALSE(is_censored(Status::converged, 2 * rate, t_max, 0.0));
    CHECK_FALSE(is_censored(Status::diverged, 2 * rate, t_max, 0.0));
    // The same rate over a horizon 4 times longer: V falls 2 e-folds more, still decaying.
    CHECK(is_censored(Status::timeout, 0.5 * rate, 4 * t_max, 0.0));
  }
  CHECK_FALSE(is_censored(Status::timeout, std::nan(""), 20.0, 0.0));
  // A decay must be visible above V's scatter: over the last quarter of 20 s a rate of 0.2/s
  // is a fall of 1 e-fold, censored with a scatter below 0.5 e-folds, not at 0.5 or above (a
  // loop at its noise floor); a scatter not recorded (NaN, an older file) leaves the rate alone.
  CHECK(is_censored(Status::timeout, 0.2, 20.0, 0.0));
  CHECK(is_censored(Status::timeout, 0.2, 20.0, 0.49));
  CHECK_FALSE(is_censored(Status::timeout, 0.2, 20.0, 0.5));
  CHECK_FALSE(is_censored(Status::timeout, 0.2, 20.0, 1.3));
  CHECK(is_censored(Status::timeout, 0.2, 20.0, std::nan("")));
  // K = 0.01: V = ||e||^2 decays at 2 K / z1* = 0.0057 /s (43). Over 20 s V falls by 11 %, 0.11
  // e-folds: stuck at t_max. Over 400 s the same decay takes 2.3 e-folds: still decaying, slow.
  const TranslationRun slow = translation_run(0.01, 20.0);
  const RunResult r = simulate(slow.L, slow.pose);
  CHECK(r.status == Status::timeout);
  CHECK(r.decay_rate == Approx(2 * 0.01 / slow.L.z1_star).epsilon(kOneTinyStep));
  CHECK_FALSE(r.censored);
  const TranslationRun longer = translation_run(0.01, 400.0);
  const RunResult l = simulate(longer.L, longer.pose);
  CHECK(l.status == Status::timeout);
  CHECK(l.decay_rate == Approx(r.decay_rate).epsilon(kOneTinyStep));
  CHECK(l.censored);
  // A noise-free exponential decay: ln V is a line, its scatter rounding.
  CHECK(l.decay_scatter < kVisibleDecay * 1e-9);
}

TEST_CASE(
    "(46) censored under pixel noise: a timeout at its noise floor is not still decaying, "
    "whatever the sign of its noisy decay_rate",
    "[simulator][settling]") {
  // The lab scene's real loop at 2 px of noise and a ball below its noise floor: it times out
  // sitting at the floor, where -ln V's slope over the last quarter is noise of either sign
  // (~0.1/s, above 1/t_max in half the trials) and ln V scatters by ~1 e-fold about it.
  const Experiment e = load_experiment(nlohmann::json::parse(R"({"scene": {"preset": "lab"},
      "simulation": {"pixel_noise_px": 2, "frame_rate_hz": 30, "t_max": 20, "tol_qv": 0.002,
                     "tol_e": 0.002, "convergence": "practical"}})"));
  const TrialSampler sampler(e);
  int timeouts = 0, noisy_rate = 0;
  for (std::int64_t k = 0; k < 8; ++k) {
    const TrialRow row = run_trial(e, sampler, k);
    if (row.run.status != Status::timeout) continue;
    ++timeouts;
    noisy_rate += row.run.decay_rate > still_decaying_rate(row.run.t_end);
    CHECK(row.run.decay_scatter > 0.1);
    CHECK_FALSE(row.run.censored);
  }
  CHECK(timeouts >= 4);
  CHECK(noisy_rate >= 1);  // the rate alone would have called these censored
}

TEST_CASE(
    "(51) V' and V_c increases are relative to the value at that step: a late increase is seen, "
    "one below the round-off floor is not",
    "[simulator][lyapunov47]") {
  // A hand-made run fed to the bookkeeping: q = 1, so V' = ||e||^2 / 2 and V_c = (c/2)||e||^2.
  // V' falls from 0.5 to ~1e-8, grows once by 2 (G dt)^2 of itself (invisible against V'(0):
  // 4e-8 of the allowance there), falls below the floor and doubles there (noise: not counted).
  const Scene scene = paper_scene();
  SimulationOptions o = converge_options();
  o.measurement = MeasurementMode::oracle;
  o.stop_on_convergence = false;
  const LoopSetup L = make_loop_setup(scene, paper_A_hat(1), Gains{2, 5, 5}, o);
  REQUIRE(std::isfinite(L.lyap_weight));
  const double A = L.vp_allowance;
  const double eps = std::numeric_limits<double>::epsilon();
  const double floor = kLyapunovFloorFactor * (eps / A) * (eps / A);
  std::vector<double> e2 = {1.0};
  while (e2.back() > 2e-8) e2.push_back(0.81 * e2.back());
  e2.push_back(e2.back() * (1 + 2 * A));  // the late increase
  while (e2.back() > 0.2 * floor) e2.push_back(0.81 * e2.back());
  e2.push_back(2 * e2.back());  // below the floor
  e2.push_back(0.5 * e2.back());
  RunRecorder run(L);
  LoopState s = initial_state(L, RelativePose{});
  for (std::size_t k = 0; k < e2.size(); ++k) {
    s.k = k;
    s.q = s.q_cont = Vector4d(1, 0, 0, 0);
    s.e = Vector3d(std::sqrt(e2[k]), 0, 0);
    s.V = lyapunov_V(s.q_cont, s.e, Branch::plus);
    s.Vp = lyapunov_Vp(s.q_cont, s.e, Branch::plus);
    s.pixels.resize(4);
    for (int i = 0; i < 4; ++i) s.pixels[i] = L.p_star[i].head<2>();
    REQUIRE(run.after_observe(s, std::nullopt));
  }
  const RunResult r = run.finish(s);
  CHECK(r.max_Vp_increase == Approx(2 * A).epsilon(kEstimate));
  CHECK(r.Vp_increase_ratio == Approx(2.0).epsilon(kEstimate));
  CHECK(r.max_Vc_increase == Approx(2 * A).epsilon(kEstimate));
  CHECK(r.Vc_increase_ratio == Approx(2.0).epsilon(kEstimate));
}

TEST_CASE(
    "(51) paper simulation 1 down to the round-off floor: no step of V' or V_c counts as growth",
    "[simulator][lyapunov47]") {
  // Over 60 s V_c falls from ~1 to its floor ~1e-27, where its relative step changes are ~1e-3,
  // far beyond (G dt)^2: the floor keeps them out.
  SimulationOptions o = converge_options();
  o.measurement = MeasurementMode::oracle;
  o.t_max = 60;
  o.stop_on_convergence = false;
  const PaperRun p = run_paper(1, o, 1000);
  const RunResult& r = p.result;
  REQUIRE(r.status == Status::converged);
  REQUIRE(p.trajectory.V.back() < kFloorReached);  // the run reached the floor
  CHECK(r.Vp_increase_ratio <= 1.0);
  CHECK(r.Vc_increase_ratio <= 1.0);
}

TEST_CASE(
    "advance keeps the held twist's exponential between frames, with the bits of "
    "computing it every step (the zero-order hold of (38), (41))",
    "[simulator]") {
  // A 30 Hz camera at dt = 1 ms holds each command over 33 periods: advance keeps (S, t)
  // (LoopState::held). A second state whose kept exponential is dropped before every advance
  // computes it every step; both must stay bitwise equal, through new commands at frames, an
  // extrinsic error, a changed dt and a changed extrinsic error.
  const Scene scene = paper_scene();
  const Vector3d g = paper_gains(1);
  SimulationOptions o;
  LoopEffects fx;
  fx.frame_rate_hz = 30;
  fx.extrinsic_R = Eigen::AngleAxisd(0.035, Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  fx.extrinsic_t = Vector3d(0.01, -0.02, 0.005);
  LoopSetup L = make_loop_setup(scene, paper_A_hat(1), Gains{g(0), g(1), g(2)}, o, fx);
  REQUIRE(L.frame_period_steps == 33);
  REQUIRE_FALSE(L.extrinsic_exact);
  LoopState kept = initial_state(L, relative_pose(paper_initial_camera(), scene.desired));
  LoopState fresh = kept;
  int reused = 0;
  for (int k = 0; k < 400; ++k) {
    if (k == 150) L.options.dt = 0.0005;                               // (the key has dt)
    if (k == 250) L.effects.extrinsic_t = Vector3d(-0.01, 0.02, 0.0);  // (and the twist moved)
    REQUIRE_FALSE(observe(L, kept).has_value());
    REQUIRE_FALSE(observe(L, fresh).has_value());
    const bool was_valid = kept.held.valid;
    const LoopState::HeldExponential before = kept.held;
    advance(L, kept);
    fresh.held.valid = false;
    advance(L, fresh);
    if (was_valid && std::memcmp(before.S, kept.held.S, sizeof before.S) == 0) ++reused;
    for (int i = 0; i < 9; ++i) REQUIRE(same_bits(kept.R(i), fresh.R(i)));
    for (int i = 0; i < 3; ++i) REQUIRE(same_bits(kept.x_f(i), fresh.x_f(i)));
  }
  CHECK(reused > 350);  // (the frames: 400 / 33 + the two changes, at most ~16 recomputed)
  CHECK(kept.held.valid);
}
