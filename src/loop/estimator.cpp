#include "vsrobust/estimator.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <stdexcept>

#include "loop/loop_internal.hpp"
#include "maths/step_kernel.hpp"

namespace vsrobust {

namespace {
std::array<Vector3d, 4> first_four(const PixelSet& p) { return {p[0], p[1], p[2], p[3]}; }
}  // namespace

DesiredView make_desired_view(const Matrix3d& A_hat, const PixelSet& p_star,
                              const PixelSet& p_v_star, HomographyMethod targets,
                              HomographyMethod vanishing, int regulated,
                              const RansacOptions& ransac) {
  if ((targets == HomographyMethod::minimal && p_star.size() != 4) ||
      (vanishing == HomographyMethod::minimal && p_v_star.size() != 4))
    throw std::invalid_argument("the minimal homography needs exactly four points");
  if (p_star.size() < 4 || p_v_star.size() < 4)
    throw std::invalid_argument("a homography needs at least four points");
  if ((targets == HomographyMethod::ransac && p_star.size() < 5) ||
      (vanishing == HomographyMethod::ransac && p_v_star.size() < 5))
    throw std::invalid_argument("RANSAC needs at least five points");
  if (regulated < 0 || regulated >= p_star.size())
    throw std::invalid_argument("regulated point out of range");
  DesiredView v;
  v.A_hat_inv = A_hat.inverse();
  v.m_hat_star.resize(p_star.size());
  v.m_hat_v_star.resize(p_v_star.size());
  for (int i = 0; i < p_star.size(); ++i) v.m_hat_star[i] = v.A_hat_inv * p_star[i];
  for (int i = 0; i < p_v_star.size(); ++i) v.m_hat_v_star[i] = v.A_hat_inv * p_v_star[i];
  v.targets_method = targets;
  v.vanishing_method = vanishing;
  v.regulated = regulated;
  if (targets == HomographyMethod::minimal)
    v.targets = prepare_source(first_four(v.m_hat_star));
  else
    v.dlt_targets = prepare_dlt_source(v.m_hat_star);
  if (vanishing == HomographyMethod::minimal)
    v.vanishing = prepare_source(first_four(v.m_hat_v_star));
  else
    v.dlt_vanishing = prepare_dlt_source(v.m_hat_v_star);
  v.ransac.options = ransac;
  v.ransac.to_pixels = A_hat.topLeftCorner<2, 2>();  // d p = A_hat d m_hat (the last row e3')
  v.m_hat_1_star = v.m_hat_star[regulated] / v.m_hat_star[regulated].z();
  const Matrix3d& Ai = v.A_hat_inv;
  v.A_hat_inv_affine = Ai(1, 0) == 0.0 && Ai(2, 0) == 0.0 && Ai(2, 1) == 0.0 && Ai(2, 2) == 1.0;
  return v;
}

namespace {
// A matrix row-major, for step_kernel.hpp's functions.
void row_major(const Matrix3d& M, double (&a)[9]) {
  for (int k = 0; k < 9; ++k) a[k] = M(k / 3, k % 3);
}
}  // namespace

namespace detail {
double inverse_cbrt(double x) { return inverse_cbrt_of(x); }  // (step_kernel.hpp)
double inverse_cbrt_special(double x) { return 1.0 / std::cbrt(x); }
}  // namespace detail

double rank_one_scale(const Matrix3d& R_hat, const Matrix3d& G) {
  // M = R_hat^-1 G = adj(R_hat) G / det R_hat: mu is computed on adj(R_hat) G and divided by
  // det R_hat once (repeated_eigenvalue_of is homogeneous): no 3x3 inverse.
  double R[9], Gr[9], adj[9], M[9];
  row_major(R_hat, R);
  row_major(G, Gr);
  adjugate_of(R, adj);
  const double det_R = R[0] * adj[0] + R[1] * adj[3] + R[2] * adj[6];
  mat_mat(adj, Gr, M);
  return repeated_eigenvalue_of(M) / det_R;
}

namespace {
using detail::Lanes;

// The measurement from the two homographies' estimates (the common tail of both paths).
inline Measurement measurement_from(const DesiredView& view, const HomographyEstimate& hv,
                                    const HomographyEstimate& hp, const Vector3d& m_hat_1,
                                    Matrix3d* H_hat) {
  const Matrix3d& G_v = hv.G;  // ~ R_hat (14), up to scale
  const Matrix3d& G_p = hp.G;  // ~ H_hat (13), up to scale
  Measurement m;
  double Gv[9], Gp[9], Rh[9];
  row_major(G_v, Gv);
  row_major(G_p, Gp);
  m.m_hat_1 = m_hat_1;  // (8), m_hat_1 / z
  m.m_hat_1_star = view.m_hat_1_star;
  const double ms[3] = {view.m_hat_1_star.x(), view.m_hat_1_star.y(), view.m_hat_1_star.z()};
  double t_det_v, mu_prime;
  measurement_of(Gv, Gp, hv.det, ms, Rh, m.z_ratio, t_det_v, mu_prime);  // (step_kernel.hpp)
  for (int k = 0; k < 9; ++k) m.R_hat(k / 3, k % 3) = Rh[k];
  m.conditioning = detail::min_or_nan(hv.conditioning, hp.conditioning);
  if (H_hat != nullptr) *H_hat = G_p * (t_det_v / mu_prime);  // H_hat = G_p / mu
  return m;
}

// m_hat_i = A_hat^-1 p_i (8), dehomogenised, for every pixel of a set (the scalar form of
// measure_image's two-lane code: the same operations).
void normalised_points(const DesiredView& view, const PixelSet& p, PlanarSet& y) {
  const Matrix3d& Ai = view.A_hat_inv;
  y.resize(p.size());
  double A[9];
  row_major(Ai, A);
  for (int i = 0; i < p.size(); ++i) {
    const double pz = p[i].z();
    normalise_pixel_of(A, view.A_hat_inv_affine && pz == 1.0, p[i].x(), p[i].y(), pz, y[i].x(),
                       y[i].y());
  }
}

// One set's homography by its method; set 0 the vanishing points, 1 the target points.
HomographyEstimate estimate_set(const DesiredView& view, int set, const PlanarSet& y,
                                RansacOutcome* outcome = nullptr) {
  const HomographyMethod method = set == 0 ? view.vanishing_method : view.targets_method;
  const HomographySource& minimal = set == 0 ? view.vanishing : view.targets;
  if (method == HomographyMethod::dlt)
    return homography_dlt_n(set == 0 ? view.dlt_vanishing : view.dlt_targets, y);
  if (method == HomographyMethod::ransac) {
    RansacSetup r = view.ransac;
    r.set = static_cast<std::uint64_t>(set);
    return homography_ransac(set == 0 ? view.m_hat_v_star : view.m_hat_star, y, r, outcome);
  }
  PlanarPoints q;
  for (int i = 0; i < 4; ++i) {
    q.u[i] = y[i].x();
    q.v[i] = y[i].y();
  }
  return homography_4pt(minimal, q);
}
}  // namespace

void detail::homography_of_set(const void* view_in, int set, const double* u, const double* v,
                               int n, int K, int l, double* G, double* det, double* conditioning) {
  const DesiredView& view = *static_cast<const DesiredView*>(view_in);
  PlanarSet y;
  y.resize(n);
  for (int i = 0; i < n; ++i) y[i] = Eigen::Vector2d(u[i * K + l], v[i * K + l]);
  const HomographyEstimate h = estimate_set(view, set, y);
  for (int k = 0; k < 9; ++k) G[k * K + l] = h.G(k / 3, k % 3);
  if (det) det[l] = h.det;
  conditioning[l] = h.conditioning;
}

PixelSet normalised_pixels(const DesiredView& view, const PixelSet& p) {
  PlanarSet y;
  normalised_points(view, p, y);
  PixelSet m_hat(p.size());
  for (int i = 0; i < p.size(); ++i) m_hat[i] = Vector3d(y[i].x(), y[i].y(), 1.0);
  return m_hat;
}

namespace {
Measurement measure_image_impl(const DesiredView& view, const PixelSet& p, const PixelSet& p_v,
                               double degenerate_tol, Matrix3d* H_hat) {
  if (view.targets_method != HomographyMethod::minimal ||
      view.vanishing_method != HomographyMethod::minimal) {
    // N or M above four, or the DLT asked for: each set on its own (docs/performance.md).
    PlanarSet yp, yv;
    normalised_points(view, p, yp);
    normalised_points(view, p_v, yv);
    RansacOutcome ransac;
    const HomographyEstimate hv = estimate_set(view, 0, yv);
    const HomographyEstimate hp = estimate_set(view, 1, yp, &ransac);
    Vector3d m_hat_1(yp[view.regulated].x(), yp[view.regulated].y(), 1.0);
    if (view.targets_method == HomographyMethod::ransac && ransac.inliers > 0 &&
        !ransac.inlier[view.regulated]) {
      // The regulated point is not in the consensus set: its m_hat_1 (8) is the fit's transfer
      // of its desired point, G m_hat_1*, dehomogenised.
      const Vector3d g = hp.G * view.m_hat_1_star;
      m_hat_1 = g / g.z();
    }
    return measurement_from(view, hv, hp, m_hat_1, H_hat);
  }
  // The paper's four and four with the minimal solution:
  // m_hat_i = A_hat^-1 p_i (8), dehomogenised: the homographies take y ~ (u, v, 1). Both point
  // sets at once on two lanes (detail::Lanes): lane 0 the vanishing points, lane 1 the target
  // points.
  double A[9];
  row_major(view.A_hat_inv, A);
  PlanarPointsPair y;
  bool unit_z = view.A_hat_inv_affine;
  for (int i = 0; i < 4; ++i) unit_z = unit_z && p_v[i].z() == 1.0 && p[i].z() == 1.0;
  for (int i = 0; i < 4; ++i) {  // (step_kernel.hpp, the lanes' code)
    Lane<2> u, v;
    normalise_pixel_of(A, unit_z, Lane<2>{p_v[i].x(), p[i].x()}, Lane<2>{p_v[i].y(), p[i].y()},
                       Lane<2>{p_v[i].z(), p[i].z()}, u, v);
    y.u[i] = Lanes(u[0], u[1]);
    y.v[i] = Lanes(v[0], v[1]);
  }
  const auto [hv, hp] = homography_4pt_pair(view.vanishing, view.targets, y, degenerate_tol);
  const int r = view.regulated;
  return measurement_from(view, hv, hp, Vector3d(y.u[r][1], y.v[r][1], 1.0), H_hat);
}
}  // namespace

Measurement measure_image(const DesiredView& view, const PixelSet& p, const PixelSet& p_v,
                          double degenerate_tol) {
  return measure_image_impl(view, p, p_v, degenerate_tol, nullptr);
}

Measurement measure_image(const DesiredView& view, const PixelSet& p, const PixelSet& p_v,
                          double degenerate_tol, Matrix3d& H_hat) {
  return measure_image_impl(view, p, p_v, degenerate_tol, &H_hat);
}

Measurement measure_image(const DesiredView& view, const PixelSet& p, const PixelSet& p_v) {
  // (a NaN bound proves nothing: the conditioning is computed)
  return measure_image(view, p, p_v, std::numeric_limits<double>::quiet_NaN());
}

Measurement measure_oracle(const Matrix3d& A_tilde, const Matrix3d& A_tilde_inv, const Matrix3d& R,
                           const Vector3d& x1, const Vector3d& x1_star) {
  Measurement m;
  m.R_hat.noalias() = A_tilde * R * A_tilde_inv;  // (14)
  m.z_ratio = x1.z() / x1_star.z();
  m.m_hat_1.noalias() = A_tilde * (x1 / x1.z());                 // (8)
  m.m_hat_1_star.noalias() = A_tilde * (x1_star / x1_star.z());  // (9)
  return m;
}

double similarity_defect(const Matrix3d& R_hat) {
  return similarity_defect_of(r_hat_minus_identity(R_hat));  // (step_kernel.hpp)
}

QuaternionEstimate estimate_quaternion(const Matrix3d& R_hat) {
  // step_kernel.hpp's, the lanes' code (in Eigen's order of summation, where Eigen sums: a
  // trace as d0 + (d1 + d2), a 3-vector's squared norm as (x^2 + y^2) + z^2).
  const RHatMinusI<double> N = r_hat_minus_identity(R_hat);
  const QuaternionLanes<double> e = estimate_quaternion_of(N, similarity_defect_of(N));
  QuaternionEstimate q;
  q.q0 = e.q0;
  q.half_chord = e.half_chord;
  q.u_plus = Vector3d(e.u_plus[0], e.u_plus[1], e.u_plus[2]);
  q.sign_strength = e.sign_strength;
  return q;
}

}  // namespace vsrobust
