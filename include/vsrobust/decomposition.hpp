#pragma once
// The decomposition of a Euclidean homography H = R + t n' (13) into the camera motion and the
// plane: Malis & Vargas 2007 ("Deeper understanding of the homography decomposition for
// vision-based control", INRIA RR-6303), their analytical solution (docs/baselines.md).
//
// Conventions (docs/paper.md): x = R x* + x_f; H = R + x_h n*' with x_h = x_f / d*, n* the unit
// normal of the target plane in F* and d* > 0 its distance (n*' x* = d* for a point x* of the
// plane). Here t = x_h and n = n*. The pixels' homography G ~ A H A^-1 gives, with an estimate
// A_hat, Â^-1 G Â = A~ H A~^-1 up to scale: a Euclidean homography only when A~ = I.
#include <Eigen/Core>
#include <array>

namespace vsrobust {

/// One solution of H = R + t n': R a rotation, t = x_f / d*, n a unit normal (in F*).
struct HomographyMotion {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  Eigen::Vector3d n = Eigen::Vector3d::Zero();
};

/// The solutions of a homography's decomposition.
struct HomographyDecomposition {
  /// H (the input divided by `scale`): middle singular value 1, det H > 0.
  Eigen::Matrix3d H = Eigen::Matrix3d::Identity();
  /// input = scale H; its sign makes det H > 0 (det H = 1 + n' R' t = d / d* for a camera that
  /// stays on the plane's side, d its current distance to the plane).
  double scale = 1;
  /// (R_a, t_a, n_a), (R_a, -t_a, -n_a), (R_b, t_b, n_b), (R_b, -t_b, -n_b): every one gives
  /// R + t n' = H. Only the first `count` are set: 4, or 1 for a pure rotation (H'H = I to
  /// rounding: t = 0, the plane's normal not observable, n = 0).
  std::array<HomographyMotion, 4> solutions;
  int count = 0;
  /// max |s_ii| / ||S||_F of S = H'H - I in the frame the formulas ran in (see
  /// decompose_homography): how far from the formulas' singular set (0 there); NaN for a pure
  /// rotation.
  double diagonal_ratio = 0;
};

/// The four solutions of H_in = scale (R + t n') for any 3x3 H_in of rank 3 (a Euclidean homography
/// up to scale, or Â^-1 G Â under calibration error: once divided by its middle singular value
/// every such matrix is R + t n' exactly, with R a rotation: the matrices with middle singular
/// value 1 are the Euclidean homographies, Ma, Soatto, Kosecka & Sastry 2004, An Invitation to
/// 3-D Vision, §5.3, Lemma 5.18; under calibration error the rotation is not the true one).
/// Malis & Vargas's analytical solution:
/// S = H'H - I, of rank 2 with one positive and one negative eigenvalue; from the row i of its
/// largest |s_ii| the two normals
///   n'_a = s_i + sqrt(M_kk) e_j + eps_jk sqrt(M_jj) e_k,  n'_b = s_i - ...
/// with M_jj the opposite of S's principal minor without row and column j and eps_jk the sign
/// of the opposite minor M_jk (of rows {i, j}, columns {i, k}; the smaller of the two square
/// roots is computed as M_jk over the larger, since M_jk^2 = M_jj M_kk, which keeps it accurate
/// where it is near 0); nu = 2 sqrt(1 + tr S - M_11 - M_22 - M_33) = 2 (1 + n' t*),
/// ||t||^2 = 2 + tr S - nu, rho^2 = 2 + tr S + nu; t*_a = (||t|| / 2)(sgn(s_ii) rho n_b -
/// ||t|| n_a) (and a <-> b); R = H (I - (2 / nu) t* n'); t = R t*.
/// The formulas are singular where S's diagonal vanishes (S != 0, s_ii = 0 for all i: a set of
/// measure zero, e.g. n = e_1, t* = (cos p - 1, sin p, 0)), and lose ~ eps_machine ||S|| /
/// max|s_ii| of accuracy near it; the set is not invariant under a rotation Q of F* (H Q has
/// S' = Q' S Q and the solutions Q' n, Q' t*, R Q), so where max |s_ii| < ||S||_F / 10 the
/// formulas also run on S' for one fixed Q and the better-conditioned frame is used.
/// Degenerate cases: t = 0 (pure rotation): S = 0 to rounding (||S||_F <= kPureRotationS), one
/// solution (H, 0, 0). t parallel to n: S = (2 tau + tau^2) n n' has rank 1, the a and b
/// solutions coincide ((n, tau n) and (-n, -tau n), tau = n' t*), which the formulas give
/// without a special case. Near t || n the decomposition itself is ill-conditioned (a and b
/// approach each other with the square root of the angle between t* and n; at t || n exactly
/// the solutions are good to ~sqrt(eps)). The normalised det H = nu / 2 = d / d*: H's rounding
/// is amplified by 1 / det H as the camera nears the plane.
/// No heap allocation.
HomographyDecomposition decompose_homography(const Eigen::Matrix3d& H_in);

/// ||S||_F at or below which H is taken as a pure rotation: a few roundings of S = H'H - I.
constexpr double kPureRotationS = 1e-14;

/// The index of the solution whose normal is nearest the known normal n_star (the largest
/// n' n_star): Malis & Vargas's disambiguation with the known plane. Of the two solutions with
/// positive depth (n' m* > 0 for the plane's points seen in F*), the true one; the others'
/// normals are -n_a or -n_b, or n_b, which differs from n_a unless t || n. 0 for a pure rotation.
/// The choice switches where n_a' n_star = n_b' n_star, and the selected (R, t) jumps there: a law
/// built on it sees a discontinuous R_hat, t_hat. Under calibration error the decomposed normals
/// are not the true one, so the switch can happen away from t || n.
int select_by_normal(const HomographyDecomposition& d, const Eigen::Vector3d& n_star);

/// ||S||_F (S = H'H - I of the normalised H) at or below which the solutions' normals are not
/// resolved: a homography estimated from pixels carries a rounding of ~1e-15 relative, which moves
/// the normals by ~1e-15 / ||S||; here by at most ~1e-7 (a pure roll in place, or a loop at its
/// round-off floor, has ||S|| ~ 1e-15 and normals of rounding alone).
constexpr double kNormalsResolvedS = 1e-8;

/// Whether d's normals are resolved: four solutions and ||S||_F > kNormalsResolvedS.
bool normals_resolved(const HomographyDecomposition& d);

/// Whether the solution `selected` of d is another branch than the one that continues the
/// previous frame's selected solution, of normal n_previous: select_by_normal(d, n_previous) !=
/// selected (the four solutions' normals n_a, -n_a, n_b, -n_b move continuously with H, so the
/// continuation is the solution whose normal is nearest the previous one). False where there
/// is nothing to continue: d's normals not resolved (normals_resolved), or n_previous = 0 (no
/// previous frame, or one whose normals were not resolved). What the column
/// decomposition_switches counts.
bool decomposition_switched(const HomographyDecomposition& d, int selected,
                            const Eigen::Vector3d& n_previous);

/// The solution of decompose_homography(H_in) selected by select_by_normal(n_star).
HomographyMotion decompose_homography(const Eigen::Matrix3d& H_in, const Eigen::Vector3d& n_star);

}  // namespace vsrobust
