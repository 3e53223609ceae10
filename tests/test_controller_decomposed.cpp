// PBVS and 2 1/2-D servoing (controller_decomposed.hpp) in a closed loop of their own at A~ = I:
// exact homographies H = R + x_f n*' / d* (13) of the lab scene's target, the decomposition
// disambiguated by n*, and the exact zero-order-hold pose update.
#include <catch2/catch.hpp>
#include <cmath>

#include "test_util.hpp"
#include "tolerances.hpp"
#include "vsrobust/controller_decomposed.hpp"
#include "vsrobust/geometry.hpp"
#include "vsrobust/simulator.hpp"

using namespace vsrobust;
using namespace vsrobust::test;

namespace {

enum class Law { pbvs, two_half_d };

struct Path {
  double line_excursion = 0;  // max distance of the tracked point from its straight line
  double largest_centre = 0;  // max ||c|| of the camera centre in F*
  double final_position = 0;  // ||x_f|| at the end
  double final_angle = 0;     // rotation angle at the end, rad
  double final_image = 0;     // ||m_1 - m_1*|| at the end
};

/// Distance of p from the segment a -> b.
double from_segment(const Vector3d& p, const Vector3d& a, const Vector3d& b) {
  const Vector3d d = b - a;
  const double s = d.squaredNorm() > 0 ? std::clamp((p - a).dot(d) / d.squaredNorm(), 0.0, 1.0) : 0;
  return (p - a - s * d).norm();
}

/// Runs a law from (R, x_f) for T seconds at step dt. The tracked straight line: the camera
/// centre c = -R' x_f from c(0) to 0 (PBVS), the regulated point's image from m_1(0) to m_1*
/// (2 1/2-D).
Path run(Law law, Matrix3d R, Vector3d x_f, double T, double dt) {
  const Scene s = lab_scene();
  const Points x_star = points_in_desired(s);
  const Vector3d n_star = plane_normal(x_star);
  const double d_star = n_star.dot(x_star[0]);
  const Vector3d x1_star = x_star[s.regulated_point];
  const Vector3d m1_star = x1_star / x1_star.z();
  const Gains g{1.0, 0.3, 0.3};  // K_omega = 1 rad/s; (K_v1 + K_v2) / d* ~ 1 / s
  Path p;
  const Vector3d c0 = -R.transpose() * x_f;
  const Vector3d x1_0 = R * x1_star + x_f, m1_0 = x1_0 / x1_0.z();
  const int steps = static_cast<int>(std::lround(T / dt));
  for (int k = 0; k <= steps; ++k) {
    const Vector3d c = -R.transpose() * x_f;
    const Vector3d x1 = R * x1_star + x_f, m1 = x1 / x1.z();
    p.largest_centre = std::max(p.largest_centre, c.norm());
    p.line_excursion =
        std::max(p.line_excursion, law == Law::pbvs ? from_segment(c, c0, Vector3d::Zero())
                                                    : from_segment(m1, m1_0, m1_star));
    if (k == steps) break;
    // A homography measured up to scale (-2.5: either sign), decomposed with the known n*.
    const Matrix3d H = -2.5 * (R + x_f * n_star.transpose() / d_star);
    const HomographyMotion m = decompose_homography(H, n_star);
    const Twist tw = law == Law::pbvs
                         ? pbvs_twist(g, m)
                         : two_half_d_twist(g, m, m1, m1_star, x1.z() / x1_star.z(), x1_star.z());
    pose_update_zoh(R, x_f, tw.v, tw.omega, dt);
  }
  const Vector3d x1 = R * x1_star + x_f;
  p.final_position = x_f.norm();
  p.final_angle = Eigen::AngleAxisd(R).angle();
  p.final_image = (x1 / x1.z() - m1_star).norm();
  return p;
}

Matrix3d about(const Vector3d& axis, double degrees) {
  return Eigen::AngleAxisd(degrees * M_PI / 180.0, axis.normalized()).toRotationMatrix();
}

/// The loop tests' general start: a 20 deg rotation, the camera centre at (0.03, -0.02, -0.08).
RelativePose general_start() {
  RelativePose general;
  general.R = so3_exp(Vector3d(0.1, -0.15, 0.3));
  general.x_f = -general.R * Vector3d(0.03, -0.02, -0.08);  // the camera centre at c(0)
  return general;
}

}  // namespace

TEST_CASE(
    "PBVS (Chaumette-Hutchinson s = (c*t_c, theta u)): a pure translation is a straight "
    "line of the camera centre, without rotation",
    "[decomposed]") {
  const Path p = run(Law::pbvs, Matrix3d::Identity(), Vector3d(0.12, -0.05, 0.2), 20.0, 0.01);
  CHECK(p.line_excursion < kMachine);
  CHECK(p.final_angle < kMachine);
  CHECK(p.final_position < kConverged);
}

TEST_CASE("PBVS: a 170 deg roll about the optical axis turns the camera in place (no retreat)",
          "[decomposed]") {
  const Path p = run(Law::pbvs, about(Vector3d::UnitZ(), 170.0), Vector3d::Zero(), 20.0, 0.01);
  CHECK(p.largest_centre < kMachine);
  CHECK(p.final_angle < kConverged);
}

TEST_CASE("PBVS: from a general start the camera centre moves on the straight line to the goal",
          "[decomposed]") {
  const Matrix3d R = about(Vector3d(1, -2, 3), 40.0);
  const Vector3d c0(0.1, 0.08, -0.15);  // the start's camera centre in F*
  const Path p = run(Law::pbvs, R, -R * c0, 20.0, 0.001);
  CHECK(p.line_excursion < kZohPath * c0.norm());
  CHECK(p.final_position < kConverged);
  CHECK(p.final_angle < kConverged);
}

TEST_CASE(
    "2 1/2-D (Malis-Chaumette-Boudet e = (x - x*, y - y*, log Z/Z*, theta u)): the "
    "regulated point moves on a straight image line",
    "[decomposed]") {
  for (const double roll : {0.0, 170.0}) {
    const Matrix3d R = about(Vector3d(0.2, -0.1, 1.0), roll) * about(Vector3d(1, 1, 0), 10.0);
    const Vector3d c0(0.06, -0.04, -0.1);
    const Path p = run(Law::two_half_d, R, -R * c0, 20.0, 0.001);
    CHECK(p.line_excursion < kZohPath * 0.5);  // of an image path < 0.5 in normalised units
    CHECK(p.final_image < kConverged);
    CHECK(p.final_position < kConverged);
    CHECK(p.final_angle < kConverged);
  }
}

TEST_CASE(
    "pbvs and 2half_d in the loop (image mode, A_hat = A): a 170 deg optical-axis roll and a "
    "general start converge - pbvs's camera centre neither retreats nor leaves its line",
    "[decomposed][simulator]") {
  const Scene scene = lab_scene();
  const SimulationOptions o = quiet_options();
  RelativePose roll;
  roll.R = so3_exp(Vector3d(0, 0, -170.0 * M_PI / 180));  // about the camera's centre
  const RelativePose general = general_start();
  for (const ControllerKind law : {ControllerKind::pbvs, ControllerKind::two_half_d}) {
    const LoopSetup L = make_loop_setup(scene, scene.A, Gains{2, 0.3, 0.3}, o, {}, law);
    const RunResult r = simulate(L, roll);
    CHECK(r.converged);
    const RunResult g = simulate(L, general);
    CHECK(g.converged);
    // At A~ = I the decomposition's selected solution is the true motion at every frame: it
    // never switches to the other branch.
    CHECK(r.decomposition_switches == 0);
    CHECK(g.decomposition_switches == 0);
    if (law == ControllerKind::pbvs) {
      CHECK(r.path.retreat_m < kMachine);
      CHECK(r.path.line_excursion_m < kMachine);
      CHECK(g.path.line_excursion_m < kZohPath * 0.09);  // of a 0.088 m path
    }
  }
}

TEST_CASE(
    "decomposition_switches: NaN for a law that decomposes nothing, a count for pbvs and "
    "2half_d, positive at A~ != I (the selected normal is not the true one)",
    "[decomposed][simulator]") {
  const Scene scene = lab_scene();
  const SimulationOptions o = quiet_options();
  const RelativePose general = general_start();
  Matrix3d A_hat = scene.A;
  A_hat(0, 0) *= 0.6;  // alpha_hat / alpha = 0.6
  CHECK(std::isnan(simulate(make_loop_setup(scene, A_hat, Gains{2, 0.3, 0.3}, o), general)
                       .decomposition_switches));
  for (const ControllerKind law : {ControllerKind::pbvs, ControllerKind::two_half_d}) {
    const RunResult r =
        simulate(make_loop_setup(scene, A_hat, Gains{2, 0.3, 0.3}, o, {}, law), general);
    // (The selection alternates near the goal, where the decomposed
    // normals turn with the pose's direction; at A~ = I, above, never.)
    CHECK(r.decomposition_switches > 0);
    CHECK(r.decomposition_switches <= static_cast<double>(r.steps + 1));
  }
}
