#include "vsrobust/geometry.hpp"

#include <Eigen/Geometry>
#include <algorithm>

namespace vsrobust {

Matrix3d Rx(double a) {
  const double c = std::cos(a), s = std::sin(a);
  Matrix3d R;
  R << 1, 0, 0, 0, c, -s, 0, s, c;
  return R;
}
Matrix3d Ry(double a) {
  const double c = std::cos(a), s = std::sin(a);
  Matrix3d R;
  R << c, 0, s, 0, 1, 0, -s, 0, c;
  return R;
}
Matrix3d Rz(double a) {
  const double c = std::cos(a), s = std::sin(a);
  Matrix3d R;
  R << c, -s, 0, s, c, 0, 0, 0, 1;
  return R;
}

namespace {
// Coefficients A = sin th / th, B = (1 - cos th)/th^2, C = (th - sin th)/th^3, with Taylor
// series below th^2 < 1e-6 where the closed forms lose digits to cancellation.
struct ExpCoefficients {
  double A, B, C;
};
ExpCoefficients exp_coefficients(double theta_sq) {
  if (theta_sq < 1e-6) {
    return {1.0 - theta_sq / 6.0 * (1.0 - theta_sq / 20.0),
            0.5 - theta_sq / 24.0 * (1.0 - theta_sq / 30.0),
            1.0 / 6.0 - theta_sq / 120.0 * (1.0 - theta_sq / 42.0)};
  }
  const double theta = std::sqrt(theta_sq);
  const double s = std::sin(theta), c = std::cos(theta);
  return {s / theta, (1.0 - c) / theta_sq, (theta - s) / (theta_sq * theta)};
}
}  // namespace

Matrix3d so3_exp(const Vector3d& w) {
  const ExpCoefficients k = exp_coefficients(w.squaredNorm());
  const Matrix3d W = skew(w);
  return Matrix3d::Identity() + k.A * W + k.B * (W * W);
}

Pose se3_exp(const Vector3d& v, const Vector3d& w) {
  const ExpCoefficients k = exp_coefficients(w.squaredNorm());
  const Matrix3d W = skew(w);
  const Matrix3d W2 = W * W;
  Pose P;
  P.R = Matrix3d::Identity() + k.A * W + k.B * W2;
  const Matrix3d J = Matrix3d::Identity() + k.B * W + k.C * W2;
  P.t.noalias() = J * v;
  return P;
}

void pose_update_zoh(Matrix3d& R, Vector3d& x_f, const Vector3d& v_c, const Vector3d& w_c,
                     double dt) {
  const Pose step = se3_exp(-dt * v_c, -dt * w_c);
  const Matrix3d R_new = step.R * R;
  const Vector3d x_new = step.R * x_f + step.t;
  R = R_new;
  x_f = x_new;
}

Vector4d quaternion_from_rotation(const Matrix3d& R) {
  // From (21): R_ii = q0^2 - |q_v|^2 + 2 q_vi^2, R - R' = -4 q0 [q_v]x (27),
  // R_ij + R_ji = 4 q_vi q_vj.
  const double tr = R.trace();
  Vector4d q;
  const double d0 = R(0, 0), d1 = R(1, 1), d2 = R(2, 2);
  if (tr >= d0 && tr >= d1 && tr >= d2) {
    const double q0 = 0.5 * std::sqrt(std::max(0.0, 1.0 + tr));
    const double f = 0.25 / q0;
    q << q0, f * (R(1, 2) - R(2, 1)), f * (R(2, 0) - R(0, 2)), f * (R(0, 1) - R(1, 0));
  } else if (d0 >= d1 && d0 >= d2) {
    const double qx = 0.5 * std::sqrt(std::max(0.0, 1.0 + d0 - d1 - d2));
    const double f = 0.25 / qx;
    q << f * (R(1, 2) - R(2, 1)), qx, f * (R(0, 1) + R(1, 0)), f * (R(0, 2) + R(2, 0));
  } else if (d1 >= d2) {
    const double qy = 0.5 * std::sqrt(std::max(0.0, 1.0 - d0 + d1 - d2));
    const double f = 0.25 / qy;
    q << f * (R(2, 0) - R(0, 2)), f * (R(0, 1) + R(1, 0)), qy, f * (R(1, 2) + R(2, 1));
  } else {
    const double qz = 0.5 * std::sqrt(std::max(0.0, 1.0 - d0 - d1 + d2));
    const double f = 0.25 / qz;
    q << f * (R(0, 1) - R(1, 0)), f * (R(0, 2) + R(2, 0)), f * (R(1, 2) + R(2, 1)), qz;
  }
  if (q(0) < 0.0) q = -q;  // (25)
  return q / q.norm();
}

Matrix3d rotation_from_quaternion(const Vector4d& q) {
  const double q0 = q(0);
  const Vector3d qv = q.tail<3>();
  return (q0 * q0 - qv.squaredNorm()) * Matrix3d::Identity() + 2.0 * qv * qv.transpose() -
         2.0 * q0 * skew(qv);  // (21)
}

double rotation_angle(const Matrix3d& R) {
  const Vector4d q = quaternion_from_rotation(R);
  return 2.0 * std::atan2(q.tail<3>().norm(), q(0));
}

}  // namespace vsrobust
