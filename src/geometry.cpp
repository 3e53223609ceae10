#include "vsrobust/geometry.hpp"

#include <Eigen/Geometry>
#include <algorithm>

#include "elementary.hpp"

namespace vsrobust {

Matrix3d Rx(double a) {
  const auto [s, c] = elementary::sincos(a);
  Matrix3d R;
  R << 1, 0, 0, 0, c, -s, 0, s, c;
  return R;
}
Matrix3d Ry(double a) {
  const auto [s, c] = elementary::sincos(a);
  Matrix3d R;
  R << c, 0, s, 0, 1, 0, -s, 0, c;
  return R;
}
Matrix3d Rz(double a) {
  const auto [s, c] = elementary::sincos(a);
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
  // The divisions are independent: two per two-lane instruction (Eigen::Array2d: each lane is
  // exactly the scalar quotient, so the coefficients are those of the scalar formulas).
  using Lanes = Eigen::Array2d;
  if (theta_sq < 1e-6) {
    const Lanes d1 = Lanes::Constant(theta_sq) / Lanes(6.0, 24.0);
    const Lanes d2 = Lanes::Constant(theta_sq) / Lanes(20.0, 30.0);
    const Lanes d3 = Lanes::Constant(theta_sq) / Lanes(120.0, 42.0);
    return {1.0 - d1[0] * (1.0 - d2[0]), 0.5 - d1[1] * (1.0 - d2[1]),
            1.0 / 6.0 - d3[0] * (1.0 - d3[1])};
  }
  const double theta = std::sqrt(theta_sq);
  const auto [s, c] = elementary::sincos(theta);
  const Lanes ab = Lanes(s, 1.0 - c) / Lanes(theta, theta_sq);
  return {ab[0], ab[1], (theta - s) / (theta_sq * theta)};
}
}  // namespace

Matrix3d so3_exp(const Vector3d& w) {
  const ExpCoefficients k = exp_coefficients(w.squaredNorm());
  const Matrix3d W = skew(w);
  return Matrix3d::Identity() + k.A * W + k.B * (W * W);
}

namespace {
// The SE(3) exponential on scalars. The operations are those of the Eigen expressions
// I + A W + B W^2, I + B W + C W^2, J v and the products of pose_update_zoh, in Eigen 3.4's
// order of summation for fixed 3x3 products (rows 0 and 1: (a + b) + c; row 2: a + (b + c)),
// so the result is the same to the bit (tested); the saving is W^2 = W W, which has zeros
// in every sum: W^2 = w w' with diagonal -(w_j^2 + w_k^2), exactly.
struct Se3 {
  double R[3][3];
  double t[3];
};

Se3 se3_exp_scalar(const Vector3d& v, const Vector3d& w) {
  const double w0 = w.x(), w1 = w.y(), w2 = w.z();
  const ExpCoefficients k = exp_coefficients((w0 * w0 + w1 * w1) + w2 * w2);
  // W = [w]x is antisymmetric with a zero diagonal, W^2 symmetric: (I + a W + b W^2)_ij is
  // 1 + b W^2_ii on the diagonal and a W_ij + b W^2_ij off it (the terms with W's zeros are
  // exact), which is what the Eigen expression gives.
  const double q00 = -(w2 * w2 + w1 * w1), q11 = -(w2 * w2 + w0 * w0),
               q22 = -(w1 * w1 + w0 * w0);                   // W^2_ii
  const double q01 = w1 * w0, q02 = w2 * w0, q12 = w2 * w1;  // W^2_ij = W^2_ji
  Se3 e;
  double J[3][3];
  auto expand = [&](double a, double b, double(&X)[3][3]) {
    const double s01 = b * q01, s02 = b * q02, s12 = b * q12;
    const double a0 = a * w0, a1 = a * w1, a2 = a * w2;
    X[0][0] = 1.0 + b * q00, X[1][1] = 1.0 + b * q11, X[2][2] = 1.0 + b * q22;
    X[0][1] = s01 - a2, X[1][0] = a2 + s01;  // W_01 = -w2, W_10 = w2
    X[0][2] = a1 + s02, X[2][0] = s02 - a1;  // W_02 = w1, W_20 = -w1
    X[1][2] = s12 - a0, X[2][1] = a0 + s12;  // W_12 = -w0, W_21 = w0
  };
  expand(k.A, k.B, e.R);
  expand(k.B, k.C, J);
  const double v0 = v.x(), v1 = v.y(), v2 = v.z();
  e.t[0] = (J[0][0] * v0 + J[0][1] * v1) + J[0][2] * v2;
  e.t[1] = (J[1][0] * v0 + J[1][1] * v1) + J[1][2] * v2;
  e.t[2] = J[2][0] * v0 + (J[2][1] * v1 + J[2][2] * v2);
  return e;
}
}  // namespace

Pose se3_exp(const Vector3d& v, const Vector3d& w) {
  const Se3 e = se3_exp_scalar(v, w);
  Pose P;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) P.R(i, j) = e.R[i][j];
    P.t(i) = e.t[i];
  }
  return P;
}

void pose_update_zoh(Matrix3d& R, Vector3d& x_f, const Vector3d& v_c, const Vector3d& w_c,
                     double dt) {
  const Se3 e = se3_exp_scalar(-dt * v_c, -dt * w_c);
  // exp R and exp x_f + t; rows 0 and 1 of each product on two lanes (as Eigen does).
  using Lanes = Eigen::Array2d;
  const auto& S = e.R;
  const Lanes s0(S[0][0], S[1][0]), s1(S[0][1], S[1][1]), s2(S[0][2], S[1][2]);
  double Rn[3][3];
  for (int j = 0; j < 3; ++j) {
    const double r0 = R(0, j), r1 = R(1, j), r2 = R(2, j);
    const Lanes top = (s0 * r0 + s1 * r1) + s2 * r2;
    Rn[0][j] = top[0];
    Rn[1][j] = top[1];
    Rn[2][j] = S[2][0] * r0 + (S[2][1] * r1 + S[2][2] * r2);
  }
  const double x0 = x_f.x(), x1 = x_f.y(), x2 = x_f.z();
  const Lanes xt = ((s0 * x0 + s1 * x1) + s2 * x2) + Lanes(e.t[0], e.t[1]);
  x_f << xt[0], xt[1], (S[2][0] * x0 + (S[2][1] * x1 + S[2][2] * x2)) + e.t[2];
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) R(i, j) = Rn[i][j];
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
  return 2.0 * elementary::atan2(q.tail<3>().norm(), q(0));
}

}  // namespace vsrobust
