// The analytical homography decomposition of Malis & Vargas 2007 (INRIA RR-6303): see
// include/vsrobust/decomposition.hpp and docs/baselines.md.
#include "vsrobust/decomposition.hpp"

#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <cmath>
#include <limits>

namespace vsrobust {

namespace {

using Eigen::Matrix3d;
using Eigen::Vector3d;

/// Below this max |s_ii| / ||S||_F the formulas also run in the rotated frame (see the header).
constexpr double kDiagonalSwitch = 0.1;

/// The fixed rotation of F* for the second frame: 1 rad about (1, 2, 3) / sqrt(14) (any rotation
/// that is not a signed permutation moves S off the singular set of the first frame).
Matrix3d second_frame() {
  return Eigen::AngleAxisd(1.0, Vector3d(1, 2, 3).normalized()).toRotationMatrix();
}

int largest_diagonal(const Matrix3d& S) {
  int i = 0;
  for (int k = 1; k < 3; ++k)
    if (std::abs(S(k, k)) > std::abs(S(i, i))) i = k;
  return i;
}

/// The opposite of S's principal 2x2 minor without row and column k: s_ij^2 - s_ii s_jj for
/// {i, j} the other two indices; >= 0 for S of rank 2 with eigenvalues of both signs (Cauchy's
/// interlacing), clamped at 0 against rounding.
double opposite_principal_minor(const Matrix3d& S, int k) {
  const int i = (k + 1) % 3, j = (k + 2) % 3;
  return std::max(0.0, S(i, j) * S(i, j) - S(i, i) * S(j, j));
}

/// The normals n_a, n_b and the translations t*_a, t*_b (in F*) of S = H'H - I, from row i
/// of S (its largest |s_ii|).
struct NormalsTranslations {
  Vector3d n_a, n_b, t_a, t_b;
  double nu;
};

NormalsTranslations solve(const Matrix3d& S, int i) {
  const int j = (i + 1) % 3, k = (i + 2) % 3;
  const double M_ii = opposite_principal_minor(S, i), M_jj = opposite_principal_minor(S, j),
               M_kk = opposite_principal_minor(S, k);
  // With S = a a' - b b' (its positive and negative parts), row i is S e_i = a a_i - b b_i, and
  // the two normals are proportional to (a + b)(a_i - b_i) and (a - b)(a_i + b_i) = S e_i +- c,
  // c = b a_i - a b_i: c_i = 0, c_j^2 = (a_i b_j - a_j b_i)^2 = M_kk, c_k^2 = M_jj, and
  // c_j c_k = s_ij s_ik - s_ii s_jk, the opposite of the minor of rows {i, j}, columns {i, k}.
  // Malis & Vargas take c_j = sqrt(M_kk), c_k = eps_jk sqrt(M_jj) with eps_jk = sgn(M_jk); the
  // square root of a minor near 0 has an absolute error of ~sqrt(eps) ||S|| (measured 1e-10 on
  // H with ||t|| ~ 0.3), so the smaller one is taken as M_jk / (the larger): M_jk^2 = M_jj M_kk
  // for S of rank 2, and the quotient keeps its error at ~eps ||S||.
  const double M_jk = S(i, j) * S(i, k) - S(i, i) * S(j, k);
  Vector3d c = Vector3d::Zero();
  if (M_kk >= M_jj) {
    c(j) = std::sqrt(M_kk);
    c(k) = c(j) > 0 ? M_jk / c(j) : 0.0;
  } else {
    c(k) = std::sqrt(M_jj);
    c(j) = M_jk / c(k);
  }
  NormalsTranslations r;
  r.n_a = (S.col(i) + c).normalized();  // n'_a
  r.n_b = (S.col(i) - c).normalized();  // n'_b
  // nu = 2 sqrt(1 + tr S - M_11 - M_22 - M_33) = 2 (1 + n' t*).
  const double sum_M = M_ii + M_jj + M_kk, X = S.trace() - sum_M;
  const double root = std::sqrt(std::max(0.0, 1.0 + X));
  r.nu = 2.0 * root;
  // ||t||^2 = 2 + tr S - nu, written without its cancellation as t -> 0:
  // 2 + tr S - 2 sqrt(1 + X) = sum_M + (sqrt(1 + X) - 1)^2, sqrt(1 + X) - 1 = X / (1 + sqrt(1 +
  // X)).
  const double shift = X / (1.0 + root);
  const double t_norm = std::sqrt(sum_M + shift * shift);
  const double rho = std::sqrt(std::max(0.0, 2.0 + S.trace() + r.nu));  // rho^2 = 2 + tr S + nu
  const double eps_ii = S(i, i) >= 0 ? 1.0 : -1.0;
  r.t_a = 0.5 * t_norm * (eps_ii * rho * r.n_b - t_norm * r.n_a);  // t*_a
  r.t_b = 0.5 * t_norm * (eps_ii * rho * r.n_a - t_norm * r.n_b);  // t*_b
  return r;
}

HomographyMotion motion(const Matrix3d& H, const Vector3d& t_star, const Vector3d& n, double nu) {
  HomographyMotion m;
  m.R = H * (Matrix3d::Identity() - (2.0 / nu) * t_star * n.transpose());  // R = H (I - 2/nu t* n')
  m.t = m.R * t_star;                                                      // t = R t*
  m.n = n;
  return m;
}

}  // namespace

HomographyDecomposition decompose_homography(const Matrix3d& H_in) {
  HomographyDecomposition d;
  const Eigen::JacobiSVD<Matrix3d> svd(H_in);
  const double sigma_2 = svd.singularValues()(1);
  d.scale = H_in.determinant() < 0 ? -sigma_2 : sigma_2;
  d.H = H_in / d.scale;
  const Matrix3d S = d.H.transpose() * d.H - Matrix3d::Identity();  // S = H'H - I
  const double S_norm = S.norm();
  if (!(S_norm > kPureRotationS)) {
    // Pure rotation (or a non-finite input, which propagates): H = R.
    d.solutions[0].R = d.H;
    d.solutions[0].t.setZero();
    d.solutions[0].n.setZero();
    d.count = 1;
    d.diagonal_ratio = std::numeric_limits<double>::quiet_NaN();
    if (!std::isfinite(S_norm)) d.solutions[0].R.setConstant(S_norm);
    return d;
  }
  int i = largest_diagonal(S);
  d.diagonal_ratio = std::abs(S(i, i)) / S_norm;
  NormalsTranslations r;
  if (d.diagonal_ratio < kDiagonalSwitch) {
    // H Q for the fixed rotation Q: S' = Q' S Q; its solutions are Q' n, Q' t*.
    const Matrix3d Q = second_frame();
    const Matrix3d S_q = Q.transpose() * S * Q;
    const int i_q = largest_diagonal(S_q);
    const double ratio_q = std::abs(S_q(i_q, i_q)) / S_norm;
    if (ratio_q > d.diagonal_ratio) {
      r = solve(S_q, i_q);
      r.n_a = Q * r.n_a;
      r.n_b = Q * r.n_b;
      r.t_a = Q * r.t_a;
      r.t_b = Q * r.t_b;
      d.diagonal_ratio = ratio_q;
    } else {
      r = solve(S, i);
    }
  } else {
    r = solve(S, i);
  }
  d.solutions[0] = motion(d.H, r.t_a, r.n_a, r.nu);
  d.solutions[2] = motion(d.H, r.t_b, r.n_b, r.nu);
  // (-t*, -n) gives the same t* n', hence the same R.
  d.solutions[1] = {d.solutions[0].R, -d.solutions[0].t, -d.solutions[0].n};
  d.solutions[3] = {d.solutions[2].R, -d.solutions[2].t, -d.solutions[2].n};
  d.count = 4;
  return d;
}

int select_by_normal(const HomographyDecomposition& d, const Vector3d& n_star) {
  int best = 0;
  for (int k = 1; k < d.count; ++k)
    if (d.solutions[k].n.dot(n_star) > d.solutions[best].n.dot(n_star)) best = k;
  return best;
}

bool normals_resolved(const HomographyDecomposition& d) {
  return d.count == 4 && (d.H.transpose() * d.H - Matrix3d::Identity()).norm() > kNormalsResolvedS;
}

bool decomposition_switched(const HomographyDecomposition& d, int selected,
                            const Vector3d& n_previous) {
  if (!normals_resolved(d) || n_previous.squaredNorm() == 0.0) return false;
  return select_by_normal(d, n_previous) != selected;
}

HomographyMotion decompose_homography(const Matrix3d& H_in, const Vector3d& n_star) {
  const HomographyDecomposition d = decompose_homography(H_in);
  return d.solutions[select_by_normal(d, n_star)];
}

}  // namespace vsrobust
