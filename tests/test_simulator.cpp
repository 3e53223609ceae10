#include <catch2/catch.hpp>

#include "tolerances.hpp"
#include "vsrobust/conditions.hpp"
#include "vsrobust/simulator.hpp"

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
  r.result = simulate(L, relative_pose(paper_initial_camera(), scene.desired), &r.trajectory, every);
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

TEST_CASE("Theorem 1 (46): the three simulations of section 8 converge within 30 s, resolved sign, both modes", "[simulator][paper]") {
  for (int sim = 1; sim <= 3; ++sim)
    for (MeasurementMode mode : {MeasurementMode::image, MeasurementMode::oracle}) {
      SimulationOptions o = converge_options();
      o.measurement = mode;
      const RunResult r = run_paper(sim, o).result;
      INFO("simulation " << sim << " mode " << (mode == MeasurementMode::image ? "image" : "oracle"));
      CHECK(r.status == Status::converged);
      CHECK(r.t_conv < 30);
      CHECK(r.final_qv_norm < kConverged);
      CHECK(r.final_e_norm < kConverged);
      CHECK(r.sign_flips == 0);
      CHECK(r.decay_rate > 0);
    }
}

TEST_CASE("Remark 1: continuity with either initial branch converges, the minus branch turns the long way round", "[simulator][paper]") {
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
    CHECK(max_qv(minus.trajectory) == Approx(1.0).margin(1e-3));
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
  CHECK(r.max_V_increase <= 10 * o.dt * o.dt);
}

TEST_CASE("with stop_on_convergence = false the run goes to t_max and stays converged", "[simulator]") {
  SimulationOptions o = converge_options();
  o.t_max = 20;
  o.stop_on_convergence = false;
  const RunResult r = run_paper(1, o).result;
  CHECK(r.status == Status::converged);
  CHECK(r.t_end == Approx(20.0));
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
    CHECK(simulate(make_loop_setup(scene, paper_A_hat(1), Gains{5, 2, 3}, o), start).status == Status::depth);
  }
  SECTION("fov = fail with a small image") {
    Scene small = scene;
    small.image_width = small.image_height = 110;
    SimulationOptions o;
    o.fov = FovPolicy::fail;
    CHECK(simulate(make_loop_setup(small, paper_A_hat(1), Gains{5, 2, 3}, o), start).status == Status::fov);
    o.fov = FovPolicy::ignore;
    CHECK(simulate(make_loop_setup(small, paper_A_hat(1), Gains{5, 2, 3}, o), start).status == Status::converged);
  }
  SECTION("degenerate: three collinear target points") {
    Scene bad = scene;
    bad.O[2] = Vector3d(0.05, 0.0, 0);  // on the line through O1, O2
    SimulationOptions o;
    CHECK(simulate(make_loop_setup(bad, paper_A_hat(1), Gains{5, 2, 3}, o), start).status == Status::degenerate);
  }
  SECTION("numerical: NaN in the state") {
    RelativePose nan_pose = start;
    nan_pose.x_f.x() = std::nan("");
    SimulationOptions o;
    CHECK(simulate(make_loop_setup(scene, paper_A_hat(1), Gains{5, 2, 3}, o), nan_pose).status == Status::numerical);
  }
}

TEST_CASE("diverged: gains far too high for the control period make the discrete loop unstable", "[simulator]") {
  const Scene scene = paper_scene();
  SimulationOptions o;
  o.dt = 0.05;
  o.measurement = MeasurementMode::oracle;
  const RunResult r = simulate(make_loop_setup(scene, paper_A_hat(1), Gains{5, 200, 300}, o),
                               relative_pose(paper_initial_camera(), scene.desired));
  CHECK((r.status == Status::diverged || r.status == Status::depth));
}

TEST_CASE("pixel noise is a function of (seed, trial, step): same key same run, other key other run", "[simulator]") {
  const Scene scene = paper_scene();
  SimulationOptions o;
  o.pixel_noise_px = 0.05;
  o.t_max = 3;
  const RelativePose pose = relative_pose(paper_initial_camera(), scene.desired);
  Trajectory a, b, c;
  simulate(make_loop_setup(scene, paper_A_hat(1), Gains{5, 2, 3}, o, NoiseKey{1, 4}), pose, &a);
  simulate(make_loop_setup(scene, paper_A_hat(1), Gains{5, 2, 3}, o, NoiseKey{1, 4}), pose, &b);
  simulate(make_loop_setup(scene, paper_A_hat(1), Gains{5, 2, 3}, o, NoiseKey{1, 5}), pose, &c);
  CHECK(a.v.back() == b.v.back());
  CHECK(a.v.back() != c.v.back());
}

TEST_CASE("trajectory rows: every k steps, the state before that period's control", "[simulator]") {
  SimulationOptions o;
  o.t_max = 1;
  const PaperRun r = run_paper(1, o, 100);
  REQUIRE(r.trajectory.size() == 11);  // t = 0, 0.1, ..., 1.0
  CHECK(r.trajectory.t[1] == Approx(0.1));
  const Vector4d q0 = quaternion_from_rotation(relative_pose(paper_initial_camera(), paper_scene().desired).R);
  CHECK((r.trajectory.q[0] - q0).norm() < kMachine);
}

namespace {
bool finite_trajectory(const Trajectory& t) {
  for (std::size_t i = 0; i < t.size(); ++i)
    if (!t.v[i].allFinite() || !t.omega[i].allFinite() || !t.q_hat[i].allFinite()) return false;
  return true;
}
RunResult run_hostile(const RelativePose& pose, SimulationOptions o, Trajectory& tr, std::uint64_t trial = 0) {
  const Scene scene = paper_scene();
  const LoopSetup L = make_loop_setup(scene, paper_A_hat(1), Gains{5, 2, 3}, o, NoiseKey{3, trial});
  return simulate(L, pose, &tr, 1);
}
}  // namespace

TEST_CASE("numerical robustness: 2 px noise, 179.9 degrees, R_hat = I, edge-on views end in a status, never NaN", "[simulator][robustness]") {
  const Scene scene = paper_scene();
  const RelativePose paper_pose = relative_pose(paper_initial_camera(), scene.desired);
  SimulationOptions o;
  o.t_max = 3;
  Trajectory tr;
  SECTION("pixel noise up to 2 px") {
    for (double sigma : {0.5, 1.0, 2.0})
      for (std::uint64_t trial = 0; trial < 5; ++trial) {
        o.pixel_noise_px = sigma;
        const RunResult r = run_hostile(paper_pose, o, tr, trial);
        CHECK(static_cast<int>(r.status) < kNumStatuses);
        CHECK(finite_trajectory(tr));
      }
  }
  SECTION("a rotation of 179.9 degrees about the ray to the target") {
    const Vector3d ray = points_in_desired(scene)[0].normalized();
    for (double deg : {179.0, 179.9, 179.99, 180.0}) {
      RelativePose pose;
      pose.R = so3_exp(-deg2rad(deg) * ray);
      const RunResult r = run_hostile(pose, o, tr);
      CHECK(static_cast<int>(r.status) < kNumStatuses);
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
      const RunResult r = run_hostile(pose, o, tr);
      CHECK(static_cast<int>(r.status) < kNumStatuses);
      CHECK(finite_trajectory(tr));
    }
  }
}
