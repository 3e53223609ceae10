#pragma once
// What the controller can measure (docs/paper.md): R_hat (14), z1/z1*, m_hat_1, m_hat_1* and the
// quaternion estimate (28)-(29), from pixels and A_hat alone (image mode) or from the true
// state (oracle mode).
#include <array>

#include "vsrobust/homography.hpp"
#include "vsrobust/names.hpp"
#include "vsrobust/scene.hpp"

namespace vsrobust {

using PixelSet = Points;  // homogeneous pixels [u, v, 1], N >= 4 of them (fixed storage)

/// How a homography is estimated from its point pairs (simulation.homography,
/// simulation.vanishing_homography): "minimal", the closed-form solution through exactly four
/// pairs (homography_4pt, the paper's case); "dlt", the normalised DLT over all pairs
/// (homography_dlt_n), the least-squares estimate of a practitioner's whole target; "ransac",
/// the DLT over the consensus set of minimal fits (homography_ransac: robust to gross errors,
/// simulation.outliers; N >= 5).
#define VSROBUST_HOMOGRAPHY_METHODS(X) X(minimal) X(dlt) X(ransac)
VSROBUST_ENUM(HomographyMethod, VSROBUST_HOMOGRAPHY_METHODS)

/// The default method for a set of n points: minimal for four (every earlier result), dlt above.
inline HomographyMethod default_homography_method(int n) {
  return n == 4 ? HomographyMethod::minimal : HomographyMethod::dlt;
}

/// The a-priori part of the measurement: the desired image and A_hat.
struct DesiredView {
  Matrix3d A_hat_inv;                         // A_hat^-1
  PixelSet m_hat_star;                        // m_hat_i* = A_hat^-1 p_i* (9)
  PixelSet m_hat_v_star;                      // m_hat_vi* = A_hat^-1 p_vi*
  Vector3d m_hat_1_star = Vector3d::UnitZ();  // m_hat_1* / z: the desired side of (42)
  // A_hat^-1 has the form of (7)'s inverse: upper triangular with (2,2) = 1 (exactly), as for
  // any calibration matrix A_hat. Then for pixels [u, v, 1] measure_image skips the products
  // with those zeros and ones, which is the general product bit for bit.
  bool A_hat_inv_affine = false;
  HomographySource targets, vanishing;   // the desired side of both homographies (minimal)
  DltSource dlt_targets, dlt_vanishing;  // the same for the DLT (dlt)
  HomographyMethod targets_method = HomographyMethod::minimal,
                   vanishing_method = HomographyMethod::minimal;
  int regulated = 0;  // the index of the point whose m_hat_1 (8) the controller regulates
  // ransac: its options, A_hat's pixel scale and the subsets' key (set: 0 the vanishing points,
  // 1 the target points; the seed and trial are the loop's, make_loop_setup)
  RansacSetup ransac;
};

/// The desired view for N target and M vanishing pixels; `minimal` needs exactly four of its
/// set (std::invalid_argument otherwise: experiments are validated before).
DesiredView make_desired_view(const Matrix3d& A_hat, const PixelSet& p_star,
                              const PixelSet& p_v_star,
                              HomographyMethod targets = HomographyMethod::minimal,
                              HomographyMethod vanishing = HomographyMethod::minimal,
                              int regulated = 0, const RansacOptions& ransac = {});

struct Measurement {
  Matrix3d R_hat;      // (14), scaled to det 1
  double z_ratio = 1;  // z1 / z1*
  Vector3d m_hat_1;    // (8)
  Vector3d m_hat_1_star;
  double conditioning = 1;  // of the two homographies (see HomographyEstimate); +infinity
                            // where measure_image(..., degenerate_tol) proved it >= the bound
};

/// Image mode: R_hat from the vanishing points' homography m_hat_v ~ R_hat m_hat_v*, scaled to
/// det R_hat = 1; H_hat from the target points, scaled so that H_hat - R_hat has rank 1;
/// z1/z1* = e3' H_hat m_hat_1* (third row of (11)). Each homography by the view's method, over
/// all of its pixels; m_hat_1 is that of the regulated point.
Measurement measure_image(const DesiredView& view, const PixelSet& p, const PixelSet& p_v);

/// measure_image() for a caller that reads the conditioning only as conditioning >=
/// degenerate_tol (the loop's degenerate-frame test): for the paper's four and four with the
/// minimal solution, where a test without square roots or divisions proves it (detail::
/// conditioning_at_least), conditioning is +infinity, not computed; otherwise (and for a
/// degenerate_tol outside [1e-100, 1] or NaN) computed, as measure_image() does (which is this
/// with a NaN bound). Everything else is measure_image()'s to the bit, and so is the test's
/// outcome (tested).
Measurement measure_image(const DesiredView& view, const PixelSet& p, const PixelSet& p_v,
                          double degenerate_tol);

/// measure_image(view, p, p_v, degenerate_tol) that also gives the target plane's homography
/// H_hat (13), the estimate scaled so that H_hat - R_hat has rank one (m_hat_i ~ H_hat m_hat_i*;
/// z1/z1* = e3' H_hat m_hat_1*), for the image-based laws (ImageFrame). The measurement is the
/// same to the bit.
Measurement measure_image(const DesiredView& view, const PixelSet& p, const PixelSet& p_v,
                          double degenerate_tol, Matrix3d& H_hat);

/// m_hat_i = A_hat^-1 p_i (8) of every pixel, dehomogenised [x, y, 1], as measure_image computes
/// them.
PixelSet normalised_pixels(const DesiredView& view, const PixelSet& p);

/// The scale mu of G = mu H_hat with H_hat = R_hat + x n' (13): mu is the repeated eigenvalue
/// of M = R_hat^-1 G, i.e. the root of the characteristic polynomial's derivative
/// 3 mu^2 - 2 tr(M) mu + c2(M) = 0 at which the polynomial is closest to zero (computed on the
/// traceless shift of M, accurate also when H_hat -> R_hat).
double rank_one_scale(const Matrix3d& R_hat, const Matrix3d& G);

/// Oracle mode: R_hat = A_tilde R A_tilde^-1, z1/z1* from the true state, m_hat = A_tilde m.
Measurement measure_oracle(const Matrix3d& A_tilde, const Matrix3d& A_tilde_inv, const Matrix3d& R,
                           const Vector3d& x1, const Vector3d& x1_star);

/// How far R_hat (det 1) is from being similar to a rotation: max(|c2(R_hat) - tr R_hat|,
/// tr R_hat - 3, -1 - tr R_hat), with c2 the sum of the principal 2x2 minors. A matrix similar
/// to a rotation has the rotation's characteristic polynomial l^3 - t l^2 + t l - 1 with
/// t = 1 + 2 cos(theta) in [-1, 3] (c2 equal to the trace); the defect is 0 to rounding for an
/// exact R_hat = A~ R A~^-1 and grows with the noise of a measured one.
double similarity_defect(const Matrix3d& R_hat);

/// The quaternion estimate of (28)-(29) with the branch of (45) resolved (docs/paper.md).
struct QuaternionEstimate {
  double q0 = 1;                        // (28)
  double half_chord = 0;                // ||q_hat_v|| = (1/2) sqrt(3 - tr R_hat)
  Vector3d u_plus = Vector3d::UnitZ();  // the unit eigenvector u_hat of the branch (45)
  double sign_strength = 0;  // |det[u_hat, x, (R_hat - I) x]|: how well the sign is resolved
};

/// q_hat0 = (1/2) sqrt(1 + tr R_hat) (28); ||q_hat_v|| = (1/2) sqrt(3 - tr R_hat) (29), where
/// 3 - tr R_hat is computed as c2(R_hat - I), the sum of the principal 2x2 minors of
/// R_hat - I (equal to 4 sin^2(theta/2) for any matrix similar to a rotation), which keeps
/// relative accuracy as theta -> 0 instead of the 1e-8 floor of 3 - tr R_hat. c2(R_hat - I)
/// = (3 - tr R_hat) + (c2(R_hat) - tr R_hat): for a measured R_hat that is not exactly similar
/// to a rotation (noise, quantization) the second term, the similarity defect, can make it
/// negative while tr R_hat < 3, and a clamp to 0 would then stop the rotation far from the goal
/// (a false resting point). So c2(R_hat - I) is used only while the defect is at rounding level
/// (kSimilarRounding); otherwise 3 - tr R_hat, which with (28) keeps q_hat a unit quaternion;
/// u_hat = the real unit eigenvector of R_hat for eigenvalue 1 (the largest cross product of
/// two rows of R_hat - I); its sign: u_+ = -sgn(u_hat' c) u_hat, with c = Im(w) x Re(w) for
/// the eigenvector w of e^{+i theta}. For any x off the axis u_hat' (x x R_hat x) is a positive
/// multiple of sin(theta) u_hat' c, so c needs no complex arithmetic.
QuaternionEstimate estimate_quaternion(const Matrix3d& R_hat);

}  // namespace vsrobust
