#pragma once
// The controller of Section 6: omega_c = -K_omega q_hat_v (38), v_c = (K_v1 + K_v2) e_hat (41),
// e_hat = (z1/z1*) m_hat_1 - m_hat_1* (42).
#include <Eigen/Core>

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
inline Vector3d angular_velocity_axis_angle(const Gains& g, double theta_hat, const Vector3d& u_hat) {
  return -g.k_omega * theta_hat * u_hat;
}

/// (41)
inline Vector3d linear_velocity(const Gains& g, const Vector3d& e_hat) {
  return (g.k_v1 + g.k_v2) * e_hat;
}

}  // namespace vsrobust
