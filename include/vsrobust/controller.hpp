#pragma once
// The control laws. The paper's (Section 6): omega_c = -K_omega q_hat_v (38),
// v_c = (K_v1 + K_v2) e_hat (41), e_hat = (z1/z1*) m_hat_1 - m_hat_1* (42); the baselines it is
// compared with; and the laws a user registers (the extension point: register_control_law).
//
// A law sees only what the measurement pipeline gives the controller (docs/paper.md): the measured
// R_hat, z1/z1*, m_hat_1, m_hat_1*, the quaternion estimate of (28)-(29) with the applied axis
// u_hat (the sign policy already applied), the gains and the time. It returns the twist
// (v_c, omega_c) in the camera frame. Every law runs in the same simulator, sweeps, rows and
// summaries; its name and version enter the results' config_hash.
#include <Eigen/Core>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "vsrobust/estimator.hpp"
#include "vsrobust/names.hpp"

namespace vsrobust {

using Eigen::Vector3d;

struct Gains {
  double k_omega = 5;  // K_omega (38), rad/s (q_hat_v is dimensionless)
  double k_v1 = 2;     // K_v1 (41), m/s (e_hat is dimensionless)
  double k_v2 = 3;     // K_v2 (41), m/s
};

/// (42)
inline Vector3d translation_error_estimate(double z_ratio, const Vector3d& m_hat_1,
                                           const Vector3d& m_hat_1_star) {
  return z_ratio * m_hat_1 - m_hat_1_star;
}

/// (38)
inline Vector3d angular_velocity(const Gains& g, const Vector3d& q_hat_v) {
  return -g.k_omega * q_hat_v;
}

/// The uncalibrated axis-angle law of [21] (Malis & Chaumette 2002): omega_c = -K_omega
/// theta_hat u_hat, theta_hat in [0, pi] the angle of R_hat (from its trace), u_hat its axis.
/// theta_hat u_hat jumps at theta = pi, where u_hat and -u_hat describe the same rotation.
inline Vector3d angular_velocity_axis_angle(const Gains& g, double theta_hat,
                                            const Vector3d& u_hat) {
  return -g.k_omega * theta_hat * u_hat;
}

/// (41)
inline Vector3d linear_velocity(const Gains& g, const Vector3d& e_hat) {
  return (g.k_v1 + g.k_v2) * e_hat;
}

/// theta u of a 3x3 matrix as ViSP's vpThetaUVector::buildFrom(const vpRotationMatrix&) computes
/// it (v3.7, with the near-pi fix of issue #371), in ViSP's convention R = exp([theta u]x):
/// s = |vee(R - R')| / 2, c = (tr R - 1) / 2, theta = atan2(s, c); where 1 + c > 1e-4,
/// theta u = vee(R - R') / (2 sinc(theta)); nearer pi the axis comes from the diagonal,
/// |u_i| = sqrt((R_ii - c) / (1 - c)), the largest component's sign from the skew part and the
/// others' from the off-diagonal sums. R is taken as it is (a measured R_hat is not orthonormal).
Vector3d theta_u_visp(const Eigen::Matrix3d& R);

/// The rotation of a measured R_hat nearest in the Frobenius norm: its polar factor U V' from
/// the SVD R_hat = U S V', with the sign of the last singular pair chosen so that det = +1.
Eigen::Matrix3d nearest_rotation(const Eigen::Matrix3d& R_hat);

/// vee of the skew-symmetric part of B: (B - B') / 2 = [vee]x.
Vector3d vee_skew_part(const Eigen::Matrix3d& B);

/// The smallest real part of the eigenvalues of a 3x3 matrix.
double min_real_eigenvalue(const Eigen::Matrix3d& N);

/// The linearisation at the goal of a theta u extracted from R_hat = A~ R A~^-1 (14), raw or
/// projected to the nearest rotation (both agree to first order): with R = exp(-[theta]x), theta
/// = 2 q_v to first order (21)-(26), theta_u_visp(R_hat) ~ -M theta with column i of M
/// vee_skew_part(A~ [e_i]x A~^-1). M = I at A~ = I.
Eigen::Matrix3d thetau_linearisation(const Eigen::Matrix3d& A_tilde);

/// What a control law sees at a frame.
struct ControlInput {
  const Measurement& measurement;   // R_hat (14), z1/z1*, m_hat_1 (8), m_hat_1* (9)
  const QuaternionEstimate& q_hat;  // (28)-(29): q_hat0, ||q_hat_v||, the branch (45)
  Vector3d u_hat;  // the applied axis (the sign policy applied): q_hat_v = ||q_hat_v|| u_hat
  const Gains& gains;
  double t;  // s
  Vector3d q_hat_v() const { return q_hat.half_chord * u_hat; }
};

/// A control law: its name (the experiment's "controller"/"controllers"), a version string
/// (entered in config_hash, so --resume never mixes two versions of a law), and its commands.
struct ControlLaw {
  std::string name, version, description;
  /// Measure with the true A instead of A_hat (the calibrated ideal).
  bool calibrated = false;
  /// An axis-angle law: with simulation.axis_angle_k_omega = "matched" it runs at K_omega / 2,
  /// the small-angle gain of (38) (q_hat_v ~ theta_hat u_hat / 2).
  bool axis_angle = false;
  /// The paper's law (38), (41): trials with it can be in Theorem 1's scope.
  bool paper_law = false;
  /// Known by name only (register_foreign_control_law): it can be read, not run.
  bool foreign = false;
  /// The decay rate of ||q_v|| at the goal per unit of the K_omega the law runs at, at A~, on
  /// the slowest mode (what a run's decay_rate measures as t -> oo), 1/s per rad/s; <= 0: not
  /// locally stable. (38): 1/2, for every A~ whose eigenvalues are positive: q_hat_v = ||q_v||
  /// A~ q_v / ||A~ q_v|| is not linear in q_v; near the goal its axis settles on A~'s eigenvector
  /// of the smallest eigenvalue, where q_hat_v = q_v and q_v' = -K_omega q_v / 2 (39).
  /// axis_angle: 1 (theta_hat u_hat = 2 q_hat_v there). The theta u laws: min Re lambda(M)
  /// (thetau_linearisation: theta' = -K M theta, linear). What simulation.axis_angle_k_omega =
  /// "matched_local" equalises. Empty: not known (matched_local then runs it at K_omega / 2).
  std::function<double(const Eigen::Matrix3d& A_tilde)> local_decay;
  /// omega_c; empty: (38).
  std::function<Vector3d(const ControlInput&)> omega;
  /// v_c; empty: (41) with e_hat of (42).
  std::function<Vector3d(const ControlInput&)> v;
};

/// The built-in laws have these ids; registered laws get the next ones.
///   quaternion             the paper's (38), (41)
///   axis_angle             [21]'s omega = -K_omega theta_hat u_hat, theta_hat from tr R_hat and
///                          u_hat the axis of (29) with the sign policy (parallel to (38))
///   calibrated_quaternion  the paper's law measured with the true A (the ideal)
///   axis_angle_thetau      omega = -K_omega theta u with theta u extracted from R_hat as a
///                          practitioner's library does for a rotation matrix (ViSP's
///                          vpThetaUVector, its own sign and its own branch near pi)
///   thetau_orthonormal     the same theta u from the rotation nearest R_hat (nearest_rotation:
///                          the projection a 2 1/2-D pipeline makes before extracting it)
enum class ControllerKind : int {
  quaternion,
  axis_angle,
  calibrated_quaternion,
  axis_angle_thetau,
  thetau_orthonormal
};

/// Register a law (before any sweep starts; not thread-safe against running sweeps). Returns
/// its id. Throws std::invalid_argument for an empty or taken name or an empty version.
ControllerKind register_control_law(ControlLaw law);
/// A law this program does not have, named by a results file that a program with that law
/// wrote: registered by name (and `version`, "?" when not known) so that the file's rows,
/// config and summaries read with their names. Simulating it throws ConfigError. Returns the
/// id of the name (the existing one if a law of that name is registered).
ControllerKind register_foreign_control_law(const std::string& name,
                                            const std::string& version = "?");
/// The law of an id (std::out_of_range for an unknown one).
const ControlLaw& control_law(ControllerKind id);
/// Every registered law's name, by id.
std::vector<std::string> control_law_names();

// The enum-name functions of names.hpp for ControllerKind read the registry.
template <>
const char* name_of<ControllerKind>(ControllerKind value);
template <>
std::optional<ControllerKind> enum_from_name<ControllerKind>(std::string_view name);
template <>
std::vector<std::string> enum_names<ControllerKind>();

}  // namespace vsrobust
