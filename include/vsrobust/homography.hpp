#pragma once
// Homography estimation from point correspondences y_i ~ G x_i (homogeneous 3-vectors),
// on fixed-size Eigen types: no heap allocation.
//
// homography_dlt<N>: the normalised direct linear transform (Hartley & Zisserman, Alg. 4.2):
//   each pair gives two rows of a 2N x 9 system (padded with zero rows to 9 x 9 for N = 4);
//   the solution is its right singular vector of the smallest singular value, de-normalised.
// homography_4pt: for exactly four pairs the DLT system has a one-dimensional null space and
//   its solution is the unique homography through the four pairs; it is computed in closed
//   form by the projective-basis construction, ~20x faster, and used in the control loop.
//   A test checks it equals homography_dlt<4>.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <Eigen/LU>
#include <algorithm>
#include <array>
#include <cmath>

namespace vsrobust {

using Eigen::Matrix3d;
using Eigen::Vector3d;

struct HomographyEstimate {
  Matrix3d G = Matrix3d::Zero();  // up to scale
  // Smallest |det| of any three of the normalised points, on either side, with columns of
  // unit length: 0 when three points are collinear (the homography is then not defined).
  double conditioning = 0.0;
};

/// Hartley normalisation of homogeneous points: translate the centroid of the dehomogenised
/// points to 0 and scale their mean distance to sqrt(2). Returns T with x_n = T x.
template <std::size_t N>
Matrix3d hartley_normalisation(const std::array<Vector3d, N>& x) {
  std::array<double, N> u, v;
  double cx = 0, cy = 0;
  for (std::size_t i = 0; i < N; ++i) {
    const double w = 1.0 / x[i].z();
    u[i] = x[i].x() * w;
    v[i] = x[i].y() * w;
    cx += u[i];
    cy += v[i];
  }
  cx /= N;
  cy /= N;
  double mean_dist = 0;
  for (std::size_t i = 0; i < N; ++i) {
    const double du = u[i] - cx, dv = v[i] - cy;
    mean_dist += std::sqrt(du * du + dv * dv);
  }
  mean_dist /= N;
  const double s = mean_dist > 0 ? std::sqrt(2.0) / mean_dist : 1.0;
  Matrix3d T;
  T << s, 0, -s * cx, 0, s, -s * cy, 0, 0, 1;
  return T;
}

/// Inverse of a Hartley normalisation matrix (scale and translation), in closed form.
inline Matrix3d hartley_inverse(const Matrix3d& T) {
  const double s = T(0, 0);
  Matrix3d Ti;
  Ti << 1.0 / s, 0, -T(0, 2) / s, 0, 1.0 / s, -T(1, 2) / s, 0, 0, 1;
  return Ti;
}

namespace detail {
/// The homography (up to scale) that takes e1, e2, e3, (1,1,1) to x1..x4:
/// [l1 x1, l2 x2, l3 x3] with [x1 x2 x3] l = x4, by Cramer's rule (l scaled by det[x1 x2 x3]).
/// `conditioning` receives the smallest |det| of three of the four points over the product of
/// their norms: the same four determinants.
inline Matrix3d from_projective_basis(const std::array<Vector3d, 4>& x, double& conditioning) {
  const Vector3d c23 = x[1].cross(x[2]), c31 = x[2].cross(x[0]), c12 = x[0].cross(x[1]);
  const double D0 = x[0].dot(c23);  // det[x1 x2 x3]
  const double D1 = x[3].dot(c23);  // det[x4 x2 x3]
  const double D2 = x[3].dot(c31);  // det[x1 x4 x3]
  const double D3 = x[3].dot(c12);  // det[x1 x2 x4]
  const double n0 = x[0].norm(), n1 = x[1].norm(), n2 = x[2].norm(), n3 = x[3].norm();
  conditioning = std::min(std::min(std::abs(D0) / (n0 * n1 * n2), std::abs(D1) / (n3 * n1 * n2)),
                          std::min(std::abs(D2) / (n0 * n3 * n2), std::abs(D3) / (n0 * n1 * n3)));
  Matrix3d B;
  B << D1 * x[0], D2 * x[1], D3 * x[2];
  return B;
}

/// Smallest |det| of three of four unit-normalised points.
inline double four_point_conditioning(const std::array<Vector3d, 4>& x) {
  double c = 0;
  from_projective_basis(x, c);
  return c;
}
}  // namespace detail

/// The fixed side of a four-point homography (the desired image): its normalisation and the
/// inverse of its projective basis, computed once per run.
struct HomographySource {
  Matrix3d to_basis = Matrix3d::Identity();  // (B(T x))^-1 T
  double conditioning = 0;
};

inline HomographySource prepare_source(const std::array<Vector3d, 4>& x) {
  const Matrix3d T = hartley_normalisation(x);
  std::array<Vector3d, 4> xn;
  for (int i = 0; i < 4; ++i) xn[i] = T * x[i];
  HomographySource s;
  s.to_basis = detail::from_projective_basis(xn, s.conditioning).inverse() * T;
  return s;
}

/// The homography y_i ~ G x_i through exactly four pairs (the DLT solution for N = 4), with
/// the x side prepared once.
inline HomographyEstimate homography_4pt(const HomographySource& x, const std::array<Vector3d, 4>& y) {
  const Matrix3d Ty = hartley_normalisation(y);
  const double s = Ty(0, 0), tx = Ty(0, 2), ty = Ty(1, 2);
  std::array<Vector3d, 4> yn;
  for (int i = 0; i < 4; ++i) yn[i] << s * y[i].x() + tx * y[i].z(), s * y[i].y() + ty * y[i].z(), y[i].z();
  HomographyEstimate h;
  double cy = 0;
  Matrix3d B = detail::from_projective_basis(yn, cy);
  h.conditioning = std::min(x.conditioning, cy);
  // Ty^-1 B in closed form: Ty^-1 = [[1/s, 0, -tx/s], [0, 1/s, -ty/s], [0, 0, 1]].
  B.row(0) = (B.row(0) - tx * B.row(2)) / s;
  B.row(1) = (B.row(1) - ty * B.row(2)) / s;
  h.G.noalias() = B * x.to_basis;
  return h;
}

/// The homography y_i ~ G x_i through exactly four pairs.
inline HomographyEstimate homography_4pt(const std::array<Vector3d, 4>& x,
                                         const std::array<Vector3d, 4>& y) {
  return homography_4pt(prepare_source(x), y);
}

/// The normalised DLT for N >= 4 pairs (least squares in the algebraic error for N > 4).
template <std::size_t N>
HomographyEstimate homography_dlt(const std::array<Vector3d, N>& x,
                                  const std::array<Vector3d, N>& y) {
  static_assert(N >= 4, "a homography needs at least four point pairs");
  const Matrix3d Tx = hartley_normalisation(x), Ty = hartley_normalisation(y);
  // Each pair gives two rows of b x (G a) = 0; the solution is the right singular vector of
  // the smallest singular value (an SVD of the 2N x 9 system, not of its normal matrix,
  // which would square its condition number).
  constexpr int kRows = 2 * static_cast<int>(N) < 9 ? 9 : 2 * static_cast<int>(N);
  Eigen::Matrix<double, kRows, 9> D = Eigen::Matrix<double, kRows, 9>::Zero();
  for (std::size_t i = 0; i < N; ++i) {
    const Vector3d a = Tx * x[i], b = Ty * y[i];
    const int r = 2 * static_cast<int>(i);
    D.template block<1, 3>(r, 3) = -b.z() * a.transpose();
    D.template block<1, 3>(r, 6) = b.y() * a.transpose();
    D.template block<1, 3>(r + 1, 0) = b.z() * a.transpose();
    D.template block<1, 3>(r + 1, 6) = -b.x() * a.transpose();
  }
  Eigen::JacobiSVD<Eigen::Matrix<double, kRows, 9>> svd(D, Eigen::ComputeFullV);
  const Eigen::Matrix<double, 9, 1> g = svd.matrixV().col(8);
  Matrix3d Gn;
  Gn << g(0), g(1), g(2), g(3), g(4), g(5), g(6), g(7), g(8);
  HomographyEstimate h;
  h.G = hartley_inverse(Ty) * Gn * Tx;
  // Conditioning from the first four pairs, on the same scale as homography_4pt.
  std::array<Vector3d, 4> x4, y4;
  for (int i = 0; i < 4; ++i) {
    x4[i] = Tx * x[i];
    y4[i] = Ty * y[i];
  }
  h.conditioning = std::min(detail::four_point_conditioning(x4), detail::four_point_conditioning(y4));
  return h;
}

}  // namespace vsrobust
