// The N-point normalised DLT (homography.hpp), out of line: its fixed-size 9 x 9 eigensolver
// is compiled once here rather than in every file that includes the header. And the
// four-point pair, step_kernel.hpp's for one trial.
#include <Eigen/Eigenvalues>

#include "maths/step_kernel.hpp"
#include "vsrobust/homography.hpp"
#include "vsrobust/random.hpp"

namespace vsrobust {

std::array<HomographyEstimate, 2> homography_4pt_pair(const HomographySource& x0,
                                                      const HomographySource& x1,
                                                      const PlanarPointsPair& y, double tol) {
  HomographyOf<Lane<2>> H[1];
  HomographyOf<Lane<2>>& h = H[0];
  for (int i = 0; i < 4; ++i) {
    h.u[i] = Lane<2>{y.u[i][0], y.u[i][1]};
    h.v[i] = Lane<2>{y.v[i][0], y.v[i][1]};
  }
  for (int k = 0; k < 9; ++k)
    h.X[k] = Lane<2>{x0.to_basis(k / 3, k % 3), x1.to_basis(k / 3, k % 3)};
  h.det_to_basis = Lane<2>{x0.det_to_basis, x1.det_to_basis};
  h.conditioning_src = Lane<2>{x0.conditioning, x1.conditioning};
  homography_4pt_pair_lanes<1>(H, tol);
  std::array<HomographyEstimate, 2> e;
  for (int s = 0; s < 2; ++s) {
    for (int k = 0; k < 9; ++k) e[s].G(k / 3, k % 3) = h.G[k][s];
    e[s].det = h.det[s];
    e[s].conditioning = h.conditioning[s];
  }
  return e;
}

HomographyEstimate homography_dlt_n(const DltSource& x, const PlanarSet& y) {
  const int n = y.size();
  HomographyEstimate h;
  double cx = 0, cy = 0;
  for (int i = 0; i < n; ++i) {
    cx += y[i].x();
    cy += y[i].y();
  }
  cx /= n;
  cy /= n;
  double mean_dist = 0;
  for (int i = 0; i < n; ++i) mean_dist += (y[i] - Eigen::Vector2d(cx, cy)).norm();
  mean_dist /= n;
  if (!std::isfinite(mean_dist)) {
    h.G.setConstant(std::numeric_limits<double>::quiet_NaN());
    h.det = h.conditioning = std::numeric_limits<double>::quiet_NaN();
    return h;
  }
  const double s = mean_dist > 0 ? std::sqrt(2.0) / mean_dist : 1.0;
  std::array<double, 6> sx{}, sy{}, sr{};
  for (int i = 0; i < n; ++i) {
    const double bx = s * (y[i].x() - cx), by = s * (y[i].y() - cy), r = bx * bx + by * by;
    const std::array<double, 6>& p = x.aa[i];
    for (int k = 0; k < 6; ++k) {
      sx[k] += bx * p[k];
      sy[k] += by * p[k];
      sr[k] += r * p[k];
    }
  }
  auto sym = [](const std::array<double, 6>& a) {
    Matrix3d m;
    m << a[0], a[1], a[2], a[1], a[3], a[4], a[2], a[4], a[5];
    return m;
  };
  using Matrix9d = Eigen::Matrix<double, 9, 9>;
  Matrix9d M = Matrix9d::Zero();
  M.block<3, 3>(0, 0) = x.S0;
  M.block<3, 3>(3, 3) = x.S0;
  M.block<3, 3>(6, 6) = sym(sr);
  M.block<3, 3>(0, 6) = -sym(sx);
  M.block<3, 3>(6, 0) = -sym(sx);
  M.block<3, 3>(3, 6) = -sym(sy);
  M.block<3, 3>(6, 3) = -sym(sy);
  const Eigen::SelfAdjointEigenSolver<Matrix9d> es(M);
  const auto& g = es.eigenvectors().col(0);
  Matrix3d Gn;
  Gn << g(0), g(1), g(2), g(3), g(4), g(5), g(6), g(7), g(8);
  Matrix3d Ty_inv;
  Ty_inv << 1.0 / s, 0, cx, 0, 1.0 / s, cy, 0, 0, 1;
  h.G.noalias() = Ty_inv * Gn * x.T;
  h.det = h.G.determinant();
  const auto& l = es.eigenvalues();
  h.conditioning = l(8) > 0 ? std::sqrt(std::max(0.0, l(1)) / l(8)) : 0.0;
  if (es.info() != Eigen::Success) h.conditioning = std::numeric_limits<double>::quiet_NaN();
  return h;
}

namespace {
// Four distinct indices of [0, n) from four uniforms: index k is the floor(u_k (n - k))-th of
// those not yet taken (sampling without replacement, one uniform4 a subset).
std::array<int, 4> distinct_four(const std::array<double, 4>& u, int n) {
  std::array<int, 4> idx{};
  for (int k = 0; k < 4; ++k) {
    int r = std::min(static_cast<int>(u[k] * (n - k)), n - k - 1);
    // the r-th free index: step over the taken ones in increasing order
    std::array<int, 4> taken = idx;
    std::sort(taken.begin(), taken.begin() + k);
    for (int j = 0; j < k; ++j)
      if (taken[j] <= r) ++r;
    idx[k] = r;
  }
  return idx;
}
}  // namespace

HomographyEstimate homography_ransac(const FixedVector<Vector3d, kMaxPoints>& x, const PlanarSet& y,
                                     const RansacSetup& r, RansacOutcome* outcome) {
  const int n = y.size();
  const int iterations = r.options.iterations;
  const double thr2 = r.options.threshold_px * r.options.threshold_px;
  FixedVector<Eigen::Vector2d, kMaxPoints> xd(n);  // the x side dehomogenised
  for (int i = 0; i < n; ++i) xd[i] = x[i].head<2>() / x[i].z();
  int best_count = 0, subsets = 0;
  double best_cost = std::numeric_limits<double>::infinity();
  FixedVector<bool, kMaxPoints> inlier(n), best(n);
  for (int i = 0; i < n; ++i) best[i] = false;
  for (int it = 0; it < iterations; ++it) {
    const auto u =
        uniform4(r.seed, r.trial, Stream::kRansac,
                 r.set * static_cast<std::uint64_t>(iterations) + static_cast<std::uint64_t>(it));
    const std::array<int, 4> s = distinct_four(u, n);
    std::array<Vector3d, 4> xs;
    PlanarPoints ys;
    for (int k = 0; k < 4; ++k) {
      xs[k] = x[s[k]];
      ys.u[k] = y[s[k]].x();
      ys.v[k] = y[s[k]].y();
    }
    const HomographySource src = prepare_source(xs);
    if (!(src.conditioning > 1e-9)) continue;  // three of the four x collinear
    const HomographyEstimate h = homography_4pt(src, ys);
    if (!(h.conditioning > 1e-9) || !h.G.allFinite()) continue;  // three of the four y collinear
    ++subsets;
    int count = 0;
    double cost = 0;
    for (int i = 0; i < n; ++i) {
      const Vector3d g = h.G * Vector3d(xd[i].x(), xd[i].y(), 1.0);
      const Eigen::Vector2d d = r.to_pixels * (y[i] - g.head<2>() / g.z());
      const double e2 = d.squaredNorm();
      inlier[i] = e2 < thr2;  // (false for a NaN error)
      if (inlier[i]) {
        ++count;
        cost += e2;
      }
    }
    if (count > best_count || (count == best_count && count > 0 && cost < best_cost)) {
      best_count = count;
      best_cost = cost;
      best = inlier;
    }
  }
  if (outcome != nullptr) {
    outcome->inliers = best_count;
    outcome->subsets = subsets;
    outcome->inlier = best;
  }
  if (best_count < 4) {
    HomographyEstimate h;
    h.G.setConstant(std::numeric_limits<double>::quiet_NaN());
    h.det = h.conditioning = std::numeric_limits<double>::quiet_NaN();
    return h;
  }
  FixedVector<Vector3d, kMaxPoints> x_in;
  PlanarSet y_in;
  for (int i = 0; i < n; ++i)
    if (best[i]) {
      x_in.push_back(x[i]);
      y_in.push_back(y[i]);
    }
  return homography_dlt_n(prepare_dlt_source(x_in), y_in);
}

}  // namespace vsrobust
