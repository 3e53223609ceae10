#pragma once
// The lens: Brown–Conrady distortion (radial k1, k2 and tangential p1, p2, in OpenCV's
// convention) of a camera A, its inverse, and nothing else. Free functions on fixed-size Eigen
// types; none allocates.
//
// A pixel p = [u, v, 1] of a camera A (upper triangular, last row e3') has the normalised
// coordinates (x, y) = A^-1 p. The lens moves them to (x', y'), with r^2 = x^2 + y^2 and
// f = 1 + k1 r^2 + k2 r^4:
//   x' = x f + 2 p1 x y + p2 (r^2 + 2 x^2)
//   y' = y f + p1 (r^2 + 2 y^2) + 2 p2 x y
// and the camera delivers A [x', y', 1] (OpenCV's projectPoints with distCoeffs
// (k1, k2, p1, p2)). k1 < 0 is barrel distortion (pixels pulled towards the centre), k1 > 0
// pincushion.
#include <Eigen/Core>

#include "vsrobust/geometry.hpp"

namespace vsrobust {

/// The coefficients of a lens (dimensionless: per unit r^2 and r^4 of normalised coordinates).
struct Lens {
  double k1 = 0, k2 = 0;  // radial
  double p1 = 0, p2 = 0;  // tangential (decentring)
  /// No distortion at all: distort_pixel and undistort_pixel return their input bit for bit.
  bool zero() const { return k1 == 0.0 && k2 == 0.0 && p1 == 0.0 && p2 == 0.0; }
};

/// The distortion of normalised coordinates xy (the formulas above), with its 2 x 2 Jacobian
/// d(x', y') / d(x, y) when `jacobian` is given.
Eigen::Vector2d distort_normalised(const Lens& lens, const Eigen::Vector2d& xy,
                                   Eigen::Matrix2d* jacobian = nullptr);

/// The pixel the lens of camera A delivers for the pinhole pixel p (A [x', y', 1]). A zero lens
/// returns p exactly.
Vector3d distort_pixel(const Matrix3d& A, const Lens& lens, const Vector3d& p);

/// Newton's method on the 2 x 2 Jacobian (quadratic convergence; OpenCV's undistortPoints uses
/// a fixed-point iteration x <- (x' - tangential(x)) / f(x), linear and slower for strong
/// lenses), started at the distorted coordinates themselves, at most kUndistortMaxIterations
/// steps, stopped when a Newton step is below kUndistortStepTol in normalised coordinates.
constexpr int kUndistortMaxIterations = 20;
constexpr double kUndistortStepTol = 1e-15;
/// After the iterations, the residual |distort(x) - x'| (normalised) above which the pixel is
/// not the image of any point: undistort_pixel returns NaN (the frame is then rejected as not
/// finite). So does a solution where the map is not locally orientation-preserving (beyond the
/// fold of a barrel lens).
constexpr double kUndistortResidualTol = 1e-12;

/// The pinhole pixel whose distorted image through the lens of camera A is p: the inverse of
/// distort_pixel, computed iteratively (above), without allocation. A zero lens returns p
/// exactly; a pixel where the iteration does not converge (the map not invertible there, or
/// p not finite) gives [NaN, NaN, 1].
Vector3d undistort_pixel(const Matrix3d& A, const Lens& lens, const Vector3d& p);

/// The controller's correction of one frame: every target pixel of p and every vanishing pixel
/// of p_v undistorted in place with its camera model A_hat and lens estimate. The vanishing
/// pixels are left as they are when one is at infinity (the frame is rejected anyway).
template <class PixelSet>
void undistort_pixels(const Matrix3d& A_hat, const Lens& lens, PixelSet& p, PixelSet& p_v,
                      bool vanishing_at_infinity) {
  for (auto& x : p) x = undistort_pixel(A_hat, lens, x);
  if (!vanishing_at_infinity)
    for (auto& x : p_v) x = undistort_pixel(A_hat, lens, x);
}

}  // namespace vsrobust
