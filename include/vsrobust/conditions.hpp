#pragma once
// The sufficient conditions (47)-(49) of Theorem 1 for one trial, with the user's bounds
// z1_star_max, m1_star_norm_max and with the trial's true z1*, ||m1*|| (docs/theory.md).
#include <Eigen/Core>

#include "vsrobust/controller.hpp"

namespace vsrobust {

using Eigen::Matrix3d;

struct Bounds {
  double z1_star_max = 3.0;       // upper bound on z1* assumed by (49), m (§8 uses 3)
  double m1_star_norm_max = 1.0;  // upper bound on ||m1*|| assumed by (49) (§8 uses 1)
};

struct ConditionReport {
  double lambda0 = 0;                             // lambda_min(1/2 (A~ + A~')) (47)
  double lambda1 = 0;                             // lambda_max(1/2 (A~ + A~')) (48)
  double eig_min_AtA = 0;                         // lambda_min(A~' A~)
  double eig_max_AtA = 0;                         // lambda_max(A~' A~)
  double kv1_bound = 0, kv2_bound = 0;            // (49) with the bounds
  double kv1_bound_true = 0, kv2_bound_true = 0;  // (49) with the true z1*, ||m1*||
  bool cond_47 = false;                           // lambda0 > 0
  bool bounds_hold = false;   // z1* <= z1_star_max and ||m1*|| <= m1_star_norm_max
  bool cond_49 = false;       // (47), both gain inequalities with the bounds, bounds_hold
  bool cond_49_true = false;  // (47), both gain inequalities with the true values
  // The sum condition (weight 1, beyond the paper): the Kv2 inequality of (49) guards a term
  // that is identically zero (e'[K_omega q_hat_v]x e = 0 in (51)-(52)), and only K_v1 + K_v2
  // enters (41), so the same proof with V' (weight c = 1 of V_c) needs only K_v1 + K_v2 >
  // z1* K_omega ||m1*||^2 / (4 lambda0^2 gamma_min) (docs/theory.md).
  double kv_sum_bound = 0, kv_sum_bound_true = 0;  // with the bounds, with the true values
  bool cond_49_sum = false;               // (47), the bounds hold, K_v1 + K_v2 > kv_sum_bound
  bool cond_49_sum_true = false;          // (47), K_v1 + K_v2 > kv_sum_bound_true
  double margin_kv1 = 0, margin_kv2 = 0;  // K_v1 / kv1_bound, K_v2 / kv2_bound
  // Theorem 1 under (47) alone (docs/theory.md): V_c = ||q_v||^2 + (1 - q0)^2 + (c/2)||e||^2
  // decreases along (39)-(40), (44) for every weight 0 < c < lyap_weight_max, with the true
  // z1*, ||m1*||; NaN where (47) fails.
  double lyap_weight_max = 0;
};

/// (49): K_v1 > z1* K_omega ||m1*||^2 / (4 lambda0^2 sqrt(1/lambda_max(A~'A~))),
///       K_v2 > (z1* K_omega / lambda0) sqrt(1/lambda_min(A~'A~)).
/// With lambda0 <= 0 the bounds are +inf: (47) fails and no gain satisfies (49).
ConditionReport check_conditions(const Matrix3d& A_tilde, const Gains& gains, const Bounds& bounds,
                                 double z1_star, double m1_star_norm);

/// The sharper condition's bound on K_v1 + K_v2: z1* K_omega ||m1*||^2 / (4 lambda0^2
/// sqrt(1 / lambda_max(A~'A~))) (+inf when lambda0 <= 0). It is the K_v1 bound of (49).
double kv_sum_bound(double lambda0, double eig_max_AtA, double k_omega, double z1_star,
                    double m1_star_norm);

/// The largest weight c of V_c = ||q_v||^2 + (1 - q0)^2 + (c/2)||e||^2 for which the proof's
/// bound of dV_c/dt is negative definite: c_max = 4 gamma_min lambda0^2 (K_v1 + K_v2) /
/// (z1* K_omega ||m1*||^2) = (K_v1 + K_v2) / kv_sum_bound(...) (so c_max = 1 exactly on the sum
/// condition's edge, 2 on that of (50)). NaN when lambda0 <= 0 ((47) fails).
double lyap_weight_max(double lambda0, double eig_max_AtA, double k_v, double k_omega,
                       double z1_star, double m1_star_norm);

/// One gain bound pair of (49).
void gain_bounds(double lambda0, double eig_min_AtA, double eig_max_AtA, double k_omega,
                 double z1_star, double m1_star_norm, double& kv1, double& kv2);

}  // namespace vsrobust
