// Issue 7: real-loop effects, each against a hand-checked case.
#include <catch2/catch.hpp>

#include "test_util.hpp"
#include "tolerances.hpp"
#include "vsrobust/runner.hpp"

using namespace vsrobust;
using namespace vsrobust::test;

namespace {
// Oracle mode with A_hat = A: q_hat = q exactly, so what the controller saw is readable.
struct Ideal {
  Scene scene = paper_scene();
  RelativePose pose = relative_pose(paper_initial_camera(), scene.desired);
  Trajectory run(SimulationOptions o, RunResult* result = nullptr) {
    o.measurement = MeasurementMode::oracle;
    o.t_max = 2;
    o.stop_on_convergence = false;
    Trajectory t;
    const RunResult r = simulate(make_loop_setup(scene, scene.A, Gains{5, 2, 3}, o), pose, &t, 1);
    if (result) *result = r;
    return t;
  }
};
}  // namespace

TEST_CASE("one frame of latency: the command at frame k is computed from the state at frame k-1", "[effects]") {
  Ideal ideal;
  SimulationOptions o;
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

TEST_CASE("frame rate: a 50 Hz camera at dt = 1 ms holds each command for 20 control periods", "[effects]") {
  Ideal ideal;
  SimulationOptions o;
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

TEST_CASE("saturation: |v| and |omega| never exceed their limits and the twist keeps its direction", "[effects]") {
  Ideal ideal;
  SimulationOptions o;
  o.v_max = 0.05;
  o.omega_max = 0.2;
  const Trajectory sat = ideal.run(o);
  const Trajectory free = ideal.run(SimulationOptions{});
  bool saturated = false;
  for (std::size_t k = 0; k < sat.size(); ++k) {
    CHECK(sat.v[k].norm() <= 0.05 * (1 + 1e-12));
    CHECK(sat.omega[k].norm() <= 0.2 * (1 + 1e-12));
    saturated = saturated || sat.omega[k].norm() > 0.2 * (1 - 1e-9) || sat.v[k].norm() > 0.05 * (1 - 1e-9);
  }
  CHECK(saturated);
  // At t = 0 both runs see the same state: the saturated command is the free one scaled.
  const double scale = sat.omega[0].norm() / free.omega[0].norm();
  CHECK((sat.v[0] - scale * free.v[0]).norm() < kMachine);
}

TEST_CASE("a zero extrinsic error reproduces the ideal run bit for bit; a nonzero one changes it", "[effects]") {
  Ideal ideal;
  RunResult a, b;
  const Trajectory base = ideal.run(SimulationOptions{}, &a);
  SimulationOptions zero;
  zero.extrinsic_R = Matrix3d::Identity();
  zero.extrinsic_t = Vector3d::Zero();
  const Trajectory same = ideal.run(zero, &b);
  REQUIRE(base.size() == same.size());
  for (std::size_t k = 0; k < base.size(); ++k) {
    CHECK(base.q[k] == same.q[k]);
    CHECK(base.e[k] == same.e[k]);
  }
  SimulationOptions rotated;
  rotated.extrinsic_R = so3_exp(deg2rad(2) * Vector3d(1, 1, 0).normalized());
  const Trajectory other = ideal.run(rotated);
  CHECK(other.q.back() != base.q.back());
  // The twist transform: w = R_e w_c, v = R_e v_c + t_e x w.
  SimulationOptions lever;
  lever.extrinsic_t = Vector3d(0.1, 0, 0);
  const Scene scene = paper_scene();
  const LoopSetup L = make_loop_setup(scene, scene.A, Gains{5, 2, 3}, lever);
  LoopState s = initial_state(L, ideal.pose);
  s.v = Vector3d(0.1, 0.2, 0.3);
  s.omega = Vector3d(0.0, 0.0, 1.0);
  LoopState expected = s;
  advance(L, s);
  pose_update_zoh(expected.R, expected.x_f, Vector3d(0.1, 0.2, 0.3) + Vector3d(0.1, 0, 0).cross(Vector3d(0, 0, 1)),
                  Vector3d(0, 0, 1), L.options.dt);
  CHECK((s.x_f - expected.x_f).norm() < kMachine);
}

TEST_CASE("pixel quantization: the controller sees whole pixels", "[effects]") {
  const Scene scene = paper_scene();
  SimulationOptions o;
  o.pixel_quantization = true;
  const LoopSetup L = make_loop_setup(scene, paper_A_hat(1), Gains{5, 2, 3}, o);
  LoopState s = initial_state(L, relative_pose(paper_initial_camera(), scene.desired));
  REQUIRE(observe(L, s) == Status::converged);
  for (int i = 0; i < 4; ++i) {
    CHECK(s.frames[0].p[i].x() == std::round(s.frames[0].p[i].x()));
    CHECK(s.frames[0].p_v[i].y() == std::round(s.frames[0].p_v[i].y()));
  }
  // The command is the one measured from the rounded pixels.
  const Measurement m = measure_image(L.view, s.frames[0].p, s.frames[0].p_v);
  CHECK((s.v - linear_velocity(L.gains, translation_error_estimate(m.z_ratio, m.m_hat_1, m.m_hat_1_star))).norm() < kMachine);
}

TEST_CASE("loop effects as experiment keys: sampled, recorded in their columns, validated", "[effects][experiment]") {
  const Experiment e = load_experiment_text(R"({"trials": 4, "simulation": {"frame_rate_hz": {"values": [30, 60]},
      "latency_frames": {"values": [0, 1, 2, 3]}, "pixel_quantization": true, "v_max": 0.5, "omega_max": 1.0,
      "t_max": 1}, "extrinsic": {"rotation_deg": 2, "lever_arm_m": {"dist": "uniform", "min": 0, "max": 0.01}}})", "t");
  const TrialSampler sampler(e);
  for (std::int64_t k = 0; k < 4; ++k) {
    const TrialRow row = run_trial(e, sampler, k);
    CHECK((row.frame_rate_hz == 30 || row.frame_rate_hz == 60));
    CHECK(row.latency_frames >= 0);
    CHECK(row.latency_frames <= 3);
    CHECK(row.pixel_quantization);
    CHECK(row.v_max == 0.5);
    CHECK(row.extrinsic_rotation_deg == 2);
    CHECK(row.extrinsic_lever_arm_m <= 0.01);
    const TrialParams p = sampler.sample(k);
    CHECK(rad2deg(rotation_angle(p.extrinsic_R)) == Approx(2.0));
  }
  CHECK_THROWS_WITH(load_experiment_text(R"({"simulation": {"latency_frames": 1.5}})", "t"), Catch::Contains("whole number of frames"));
  CHECK_THROWS_WITH(load_experiment_text(R"({"simulation": {"latency_frames": 16}})", "t"), Catch::Contains("must be >= 0 and <= 15"));
  CHECK_THROWS_WITH(load_experiment_text(R"({"extrinsic": {"rotation_deg": -1}})", "t"), Catch::Contains("/extrinsic/rotation_deg = -1"));
}
