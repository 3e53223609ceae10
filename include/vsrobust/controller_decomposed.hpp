#pragma once
// The laws built on the homography decomposition (decomposition.hpp; docs/baselines.md):
// position-based servoing (PBVS) on s = (c*t_c, theta u), Chaumette & Hutchinson 2006 (Part I,
// PBVS with the current camera's position in F*), and 2 1/2-D servoing, Malis, Chaumette &
// Boudet 1999 (IEEE TRA 15(2)): theta u from the decomposed rotation and the extended image
// coordinates (x, y, log Z) of the regulated point.
//
// Conventions (docs/paper.md): R maps F* to F (x = R x* + x_f) and is exp(-theta [u]x) (21);
// a practitioner's theta u (ViSP's, theta_u_visp) of R is minus the (21) axis times the angle,
// so omega_c = -K_omega theta u of c*R_c = R' is omega_c = K_omega theta_u_visp(R), as
// axis_angle_thetau has it. A static point moves as xdot = -v_c - omega_c x x (the
// convention of both papers).
#include <Eigen/Core>
#include <vector>

#include "vsrobust/controller.hpp"
#include "vsrobust/decomposition.hpp"
#include "vsrobust/scene.hpp"

namespace vsrobust {

/// The unit normal of the plane through N >= 3 points x_i (least squares: the eigenvector of
/// the smallest eigenvalue of their scatter about the centroid), oriented so that n' xbar > 0
/// (xbar the centroid: the plane's distance d = n' x is positive for points in front of the
/// camera). For the taught desired points x_hat_i* = z_i* m_hat_i* (m_hat_i* = A_hat^-1 p_i*)
/// this is the normal the decomposition of A_hat^-1 G A_hat is disambiguated with: A~^-T n*
/// normalised, n* itself at A~ = I.
Vector3d plane_normal(const Points& x);

/// PBVS (Chaumette & Hutchinson 2006, s = (c*t_c, theta u), s* = 0): v_c = -lambda R c*t_c and
/// omega_c = -lambda theta u(c*R_c). With c*t_c = -R' x_f (the camera centre in F*) and the
/// decomposition's t = x_f / d*: v_c = (K_v1 + K_v2) t (lambda d* = K_v1 + K_v2, in m/s as in
/// (41)) and omega_c = K_omega theta_u_visp(R). At exact measurements the camera centre c obeys
/// cdot = R' v_c = -(K_v1 + K_v2) / d* c: a straight line to the goal.
Twist pbvs_twist(const Gains& g, const HomographyMotion& m);

/// 2 1/2-D (Malis, Chaumette & Boudet 1999): e = (e_v, theta u) with e_v = (x - x*, y - y*,
/// log(Z / Z*)) of the regulated point (m_hat_1 = (x, y, 1), m_hat_1* = (x*, y*, 1), Z / Z* =
/// z_ratio) and the interaction e_v' = L_v v + L_omega omega,
///   L_v = (1 / Z) [[-1, 0, x], [0, -1, y], [0, 0, -1]],
///   L_omega = [[x y, -(1 + x^2), y], [1 + y^2, -x y, -x], [-y, x, 0]];
/// e' = -lambda e gives omega_c = K_omega theta_u_visp(R) and
///   v_c = -L_v^-1 (lambda_v e_v + L_omega omega_c) = Z M (lambda_v e_v + L_omega omega_c),
/// M = [[1, 0, x], [0, 1, y], [0, 0, 1]] (L_v^-1 = -Z M), Z = z_ratio z1_star_hat, and
/// lambda_v z1_star_hat = K_v1 + K_v2: v_c = z_ratio M ((K_v1 + K_v2) e_v + z1_star_hat
/// L_omega omega_c). z1_star_hat: the regulated point's desired depth as taught (m).
Twist two_half_d_twist(const Gains& g, const HomographyMotion& m, const Vector3d& m_hat_1,
                       const Vector3d& m_hat_1_star, double z_ratio, double z1_star_hat);

/// L_omega above: the rotational part of the interaction of (x, y, log Z); its first two rows
/// are those of interaction_matrix (Chaumette & Hutchinson's (11)).
Eigen::Matrix3d extended_interaction_omega(double x, double y);

/// The decomposition of an image-based frame (ControlInput::image()): frame.H_hat decomposed
/// and disambiguated by plane_normal of the taught desired points x_hat_i* = z_i* m_hat_i*.
/// With a trace (ControlInput::trace), the solutions and the selected index are written to it.
HomographyMotion decompose_frame(const ImageFrame& frame, LawTrace* trace = nullptr);

/// The built-in laws `pbvs` (pbvs_twist) and `2half_d` (two_half_d_twist, Z* the regulated
/// point's taught depth z_1*), both image_based and axis_angle (theta u ~ 2 q_v near the goal:
/// simulation.axis_angle_k_omega = "matched" runs them at K_omega / 2); in this order after
/// the laws of controller.cpp (ControllerKind::pbvs, ControllerKind::two_half_d).
std::vector<ControlLaw> decomposed_laws();

}  // namespace vsrobust
