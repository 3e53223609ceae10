#pragma once
// Homography estimation from point correspondences y_i ~ G x_i (homogeneous 3-vectors),
// on fixed-size Eigen types: no heap allocation.
//
// homography_dlt<N>: the normalised direct linear transform (Hartley & Zisserman, Alg. 4.2):
//   each pair gives two rows of a 2N x 9 system (padded with zero rows to 9 x 9 for N = 4);
//   the solution is its right singular vector of the smallest singular value, de-normalised.
// homography_4pt: for exactly four pairs the DLT system has a one-dimensional null space and
//   its solution is the unique homography through the four pairs; it is computed in closed
//   form by the projective-basis construction, ~100x faster, and used in the control loop.
//   A test checks it equals homography_dlt<4>.
// homography_dlt_n: the normalised DLT over N >= 4 pairs (up to kMaxPoints), for the loop's
//   least-squares estimate from a whole target (simulation.homography = "dlt"), in fixed
//   storage with the fixed side prepared once (prepare_dlt_source); no allocation. The fixed
//   (desired) side is prepared once (prepare_source); per step the moving side costs ~200 flops,
//   one division and five square roots, with no 3x3 inverse, and the loop's two homographies are
//   computed together on two SIMD lanes (homography_4pt_pair; docs/performance.md).
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <Eigen/LU>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>

#include "vsrobust/fixed_vector.hpp"

namespace vsrobust {

using Eigen::Matrix3d;
using Eigen::Vector3d;

struct HomographyEstimate {
  Matrix3d G = Matrix3d::Zero();  // up to scale
  // Smallest |det| of any three of the normalised points, on either side, with columns of
  // unit length: 0 when three points are collinear (the homography is then not defined).
  double conditioning = 0.0;
  // det G, for the G above (homography_4pt: from the determinants of its projective basis, a
  // product, without cancellation; homography_dlt: G.determinant()).
  double det = 0.0;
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
  double det_to_basis = 1;  // det to_basis
};

inline HomographySource prepare_source(const std::array<Vector3d, 4>& x) {
  const Matrix3d T = hartley_normalisation(x);
  std::array<Vector3d, 4> xn;
  for (int i = 0; i < 4; ++i) xn[i] = T * x[i];
  HomographySource s;
  s.to_basis = detail::from_projective_basis(xn, s.conditioning).inverse() * T;
  s.det_to_basis = s.to_basis.determinant();
  return s;
}

/// One side of a four-point homography as dehomogenised points: y_i ~ (u_i, v_i, 1).
struct PlanarPoints {
  std::array<double, 4> u{}, v{};
};

/// y_i / z_i; z_i == 1 (the loop's case: pixels [u, v, 1] through an upper-triangular A_hat^-1)
/// is passed through, which is what the division would give.
inline PlanarPoints dehomogenise(const std::array<Vector3d, 4>& y) {
  PlanarPoints p;
  for (int i = 0; i < 4; ++i) {
    const double z = y[i].z();
    p.u[i] = z == 1.0 ? y[i].x() : y[i].x() / z;
    p.v[i] = z == 1.0 ? y[i].y() : y[i].y() / z;
  }
  return p;
}

namespace detail {
/// Two homographies' worth of one scalar: lane 0 for the first, lane 1 for the second. The
/// loop measures two four-point homographies per step (vanishing points and target points)
/// with the same arithmetic, so they are computed together, each operation on both lanes at
/// once: one SIMD instruction where the target has them (SSE2 on x86-64), halving the
/// instructions and in particular the divisions and square roots, which dominate the step's
/// cost (docs/performance.md). Every lane gets exactly the scalar result (IEEE arithmetic,
/// division and square root included, is correctly rounded whatever the width); a single
/// homography runs the same code with both lanes equal, so the entry points agree to the bit
/// (tested).
using Lanes = Eigen::Array2d;
}  // namespace detail

/// The moving sides of two four-point homographies, y_i ~ (u_i, v_i, 1): lane k of u[i], v[i]
/// for homography k.
struct PlanarPointsPair {
  std::array<detail::Lanes, 4> u, v;
};

namespace detail {
/// min(a, b), NaN if either is NaN (std::min drops a NaN second argument): a conditioning of
/// NaN must reach the degenerate test.
inline double min_or_nan(double a, double b) { return std::isnan(b) || b < a ? b : a; }
}  // namespace detail

/// homography_4pt_pair() (below) for a caller that compares the conditioning only with a bound
/// tol (the loop's degenerate-frame test, conditioning >= tol): where a test without roots or
/// divisions proves both conditionings >= tol, and both prepared sides' are, they are not
/// computed and are +infinity; otherwise (and always for a tol outside [1e-100, 1] or NaN) they
/// are computed. G and det are the same to the bit either way, and so is every decision
/// conditioning >= tol (tested). Out of line (src/maths/homography.cpp): the one implementation of
/// the pair, which the sweep's lanes run for several trials at once (docs/performance.md).
std::array<HomographyEstimate, 2> homography_4pt_pair(const HomographySource& x0,
                                                      const HomographySource& x1,
                                                      const PlanarPointsPair& y, double tol);

/// Two homographies y_i ~ G x_i through exactly four pairs each (the DLT solution for N = 4),
/// with their x sides prepared once, in closed form and on two lanes (detail::Lanes): no 3x3
/// inverse, and for both together two divisions and five square roots (SIMD instructions),
/// none of them on the way to G (they are for the conditioning).
///
/// With T the Hartley normalisation of the y_i and n_i = T y_i, the basis matrix of the
/// normalised points is B(n) = [D1 n1, D2 n2, D3 n3], and T^-1 B(n) = [D1 y1, D2 y2, D3 y3]:
/// the de-normalisation is exact in the points themselves, so G = [D1 y1, D2 y2, D3 y3]
/// to_basis, with the determinants D_k taken on the well-conditioned normalised points, or,
/// G being up to scale, on the centred ones (src/maths/step_kernel.hpp). (For homogeneous
/// y_i = z_i (u_i, v_i, 1) the common factor z1 z2 z3 z4 drops out as well.) Of the rows of G,
/// the third is D1 t1 + D2 t2 + D3 t3 (t_k the rows of to_basis), the first two the same sums
/// weighted by u_k and v_k. det G = det[y1 y2 y3] D1 D2 D3 det to_basis, and
/// det[y1 y2 y3] = det[c1 c2 c3] = D0 (centring is a shear of the homogeneous coordinates).
inline std::array<HomographyEstimate, 2> homography_4pt_pair(const HomographySource& x0,
                                                             const HomographySource& x1,
                                                             const PlanarPointsPair& y) {
  // (a NaN bound proves nothing: the conditioning is computed)
  return homography_4pt_pair(x0, x1, y, std::numeric_limits<double>::quiet_NaN());
}

/// The same for two sets of points given one by one.
inline std::array<HomographyEstimate, 2> homography_4pt_pair(const HomographySource& x0,
                                                             const PlanarPoints& y0,
                                                             const HomographySource& x1,
                                                             const PlanarPoints& y1) {
  PlanarPointsPair y;
  for (int i = 0; i < 4; ++i) {
    y.u[i] = detail::Lanes(y0.u[i], y1.u[i]);
    y.v[i] = detail::Lanes(y0.v[i], y1.v[i]);
  }
  return homography_4pt_pair(x0, x1, y);
}

/// One homography y_i ~ G x_i through exactly four pairs, with the x side prepared once: the
/// pair's code with both lanes the same (the same cost: the lanes are one instruction).
inline HomographyEstimate homography_4pt(const HomographySource& x, const PlanarPoints& y) {
  return homography_4pt_pair(x, y, x, y)[0];
}

/// The same for homogeneous y_i.
inline HomographyEstimate homography_4pt(const HomographySource& x,
                                         const std::array<Vector3d, 4>& y) {
  return homography_4pt(x, dehomogenise(y));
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
  h.det = h.G.determinant();
  // Conditioning from the first four pairs, on the same scale as homography_4pt.
  std::array<Vector3d, 4> x4, y4;
  for (int i = 0; i < 4; ++i) {
    x4[i] = Tx * x[i];
    y4[i] = Ty * y[i];
  }
  h.conditioning =
      std::min(detail::four_point_conditioning(x4), detail::four_point_conditioning(y4));
  return h;
}

/// One side of an N-point homography as dehomogenised points y_i ~ (u_i, v_i, 1).
using PlanarSet = FixedVector<Eigen::Vector2d, kMaxPoints>;

/// The fixed side of an N-point normalised DLT (the desired image), prepared once per run:
/// the Hartley normalisation T of the x_i, the normalised points a_i = T x_i / (T x_i)_z, and
/// the products a_i a_i' (their six distinct entries) that every step's system is made of.
struct DltSource {
  Matrix3d T = Matrix3d::Identity();
  FixedVector<std::array<double, 6>, kMaxPoints> aa;  // (a a')_00, _01, _02, _11, _12, _22
  Matrix3d S0 = Matrix3d::Zero();                     // sum_i a_i a_i'
  int size() const { return aa.size(); }
};

template <int Cap>
DltSource prepare_dlt_source(const FixedVector<Vector3d, Cap>& x) {
  // hartley_normalisation on the fixed-capacity points (the same arithmetic).
  const int n = x.size();
  double cx = 0, cy = 0;
  for (int i = 0; i < n; ++i) {
    cx += x[i].x() / x[i].z();
    cy += x[i].y() / x[i].z();
  }
  cx /= n;
  cy /= n;
  double mean_dist = 0;
  for (int i = 0; i < n; ++i) {
    const double du = x[i].x() / x[i].z() - cx, dv = x[i].y() / x[i].z() - cy;
    mean_dist += std::sqrt(du * du + dv * dv);
  }
  mean_dist /= n;
  const double sc = mean_dist > 0 ? std::sqrt(2.0) / mean_dist : 1.0;
  DltSource src;
  src.T << sc, 0, -sc * cx, 0, sc, -sc * cy, 0, 0, 1;
  for (int i = 0; i < n; ++i) {
    const Vector3d a = src.T * (x[i] / x[i].z());
    src.aa.push_back(
        {a(0) * a(0), a(0) * a(1), a(0) * a(2), a(1) * a(1), a(1) * a(2), a(2) * a(2)});
    src.S0 += a * a.transpose();
  }
  return src;
}

/// The normalised DLT (Hartley & Zisserman, Alg. 4.2) for N >= 4 pairs y_i ~ G x_i, the x side
/// prepared (prepare_dlt_source), the y side dehomogenised, in the same order.
///
/// With b_i = T_y y_i = (b_x, b_y, 1), each pair gives the two rows r1 = [0', -a', b_y a'] and
/// r2 = [a', 0', -b_x a'] of D g = 0 (g = G_n by rows); the estimate is the g minimising
/// ||D g|| with ||g|| = 1: the eigenvector of the smallest eigenvalue of D'D. D'D is formed
/// blockwise without D: [[S0, 0, -Sx], [0, S0, -Sy], [-Sx, -Sy, Sr]] with S0 = sum a a' (fixed),
/// Sx = sum b_x a a', Sy = sum b_y a a', Sr = sum (b_x^2 + b_y^2) a a' (18 multiply-adds a
/// point), and solved by a fixed-size 9 x 9 symmetric eigensolver. (D'D squares D's condition
/// number, which Hartley's normalisation keeps O(1) for a target that fills part of the image;
/// the exact-pixel test recovers G to ~1e-12.) G = T_y^-1 G_n T_x.
/// conditioning: sqrt(l_2 / l_9) of D'D's eigenvalues l_1 <= ... <= l_9, i.e. sigma_8 / sigma_1
/// of D: 0 when the solution is not unique (all points on a line, or all but one), on the
/// scale of homography_4pt's (both are O(1) for a good view and linear in the distance from a
/// degenerate one); NaN for points that are not finite.
HomographyEstimate homography_dlt_n(const DltSource& x,
                                    const PlanarSet& y);  // src/maths/homography.cpp

/// y_i / z_i of homogeneous points, for homography_dlt_n.
template <int Cap>
PlanarSet dehomogenise(const FixedVector<Vector3d, Cap>& y) {
  PlanarSet p(y.size());
  for (int i = 0; i < y.size(); ++i) p[i] = y[i].template head<2>() / y[i].z();
  return p;
}

/// The normalised DLT over all pairs of two homogeneous point sets of equal size >= 4.
template <int Cap>
HomographyEstimate homography_dlt_n(const FixedVector<Vector3d, Cap>& x,
                                    const FixedVector<Vector3d, Cap>& y) {
  return homography_dlt_n(prepare_dlt_source(x), dehomogenise(y));
}

/// RANSAC's settings (experiment key simulation.ransac).
struct RansacOptions {
  double threshold_px = 3.0;  // a pair is an inlier when its transfer error is below this, px
  int iterations = 100;       // the minimal subsets tried per homography and frame
};

/// What a RANSAC fit needs besides its pairs: the options, the map from a displacement of the
/// normalised y side to pixels (the upper-left 2 x 2 of A_hat: the loop's y = A_hat^-1 p) and
/// the counter-based key of its subsets (the trial's seed and index; set tells a trial's
/// homographies apart).
struct RansacSetup {
  RansacOptions options;
  Eigen::Matrix2d to_pixels = Eigen::Matrix2d::Identity();
  std::uint64_t seed = 0, trial = 0, set = 0;
};

/// A RANSAC fit's diagnostics.
struct RansacOutcome {
  int inliers = 0;  // the consensus set's size (0: no subset gave a homography)
  int subsets = 0;  // subsets that gave a homography (the others had three collinear points)
  FixedVector<bool, kMaxPoints> inlier;  // per pair: in the consensus set
};

/// The homography y_i ~ G x_i robust to gross errors in the y_i (Fischler & Bolles 1981;
/// Hartley & Zisserman, Alg. 4.4): options.iterations minimal subsets of four distinct pairs,
/// drawn by the counter-based generator (Stream::kRansac, counter set iterations + iteration:
/// the same subsets every frame of a trial, drawn independently of the pixels), each fitted
/// through its four pairs (homography_4pt); a pair is an inlier of a fit when its transfer error
/// ||to_pixels (y_i - G x_i / z)|| is below threshold_px; the largest consensus set wins (ties:
/// the smaller sum of squared inlier errors, then the earlier subset) and the estimate is the
/// normalised DLT over it (homography_dlt_n). Subsets with three collinear points (conditioning
/// below 1e-9) are skipped; when none gives a homography the estimate is NaN (the loop's frame
/// is then rejected as degenerate). N >= 5 pairs (with four every subset is the whole set).
/// When every pair is an inlier the estimate is homography_dlt_n over all pairs, to the bit.
HomographyEstimate homography_ransac(const FixedVector<Vector3d, kMaxPoints>& x, const PlanarSet& y,
                                     const RansacSetup& r,
                                     RansacOutcome* outcome = nullptr);  // src/maths/homography.cpp

}  // namespace vsrobust
