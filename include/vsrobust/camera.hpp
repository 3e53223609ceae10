#pragma once
// The pinhole camera of Section 2: the calibration matrix (7), projection (6) and the
// calibration error matrix (10).
#include <Eigen/Core>

namespace vsrobust {

using Eigen::Matrix3d;
using Eigen::Vector2d;
using Eigen::Vector3d;

/// The intrinsic parameters of (7): alpha, beta (px), skew angle phi (rad), principal point.
struct Intrinsics {
  double alpha = 0, beta = 0, phi = 0, u0 = 0, v0 = 0;
};

/// A (7) = [[alpha, -alpha cot phi, u0], [0, beta / sin phi, v0], [0, 0, 1]].
Matrix3d calibration_matrix(const Intrinsics& k);

/// The inverse of (7) for an upper-triangular A with A(2,2) = 1 (fails if A is not of
/// that form: check with is_calibration_matrix first).
Intrinsics intrinsics_of(const Matrix3d& A);

/// True when A is upper triangular with A(2,2) = 1 and positive A(0,0), A(1,1).
bool is_calibration_matrix(const Matrix3d& A);

/// Normalised coordinates m = x / z (1).
inline Vector3d normalise(const Vector3d& x) { return x / x.z(); }

/// p = A m (6) for a point x in the camera frame: the pixel [u, v, 1].
inline Vector3d project(const Matrix3d& A, const Vector3d& x) { return A * (x / x.z()); }

/// A_tilde = A_hat^-1 A (10), for upper-triangular A_hat (back substitution).
Matrix3d calibration_error(const Matrix3d& A_hat, const Matrix3d& A);

}  // namespace vsrobust
