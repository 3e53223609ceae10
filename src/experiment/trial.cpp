#include "vsrobust/trial.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <type_traits>
#include <map>
#include <memory>
#include <stdexcept>

#include "maths/elementary.hpp"
#include "experiment/sampled_parameters.hpp"
#include "loop/simulate_lanes.hpp"
#include "vsrobust/boundary.hpp"
#include "vsrobust/local_stability.hpp"
#include "vsrobust/summary.hpp"

namespace vsrobust {

// The columns of /trials: name, unit, type, description, the field of TrialRow it reads, and
// the version of the file format that introduced it (a file of version v has exactly the
// columns with since <= v). One list, used for writing, reading, summaries and MPI messages.
#define VSROBUST_COLUMNS(X)                                                                        \
  X(trial, "1", i64, "trial index k", trial, 1)                                                    \
  X(controller, "1", i32, "rotation law code; names in the attribute 'names'", controller, 1)      \
  X(status, "1", i32, "outcome code; names in the attribute 'names'", run.status, 1)               \
  X(converged, "1", u8, "1 if converged (status 0)", run.converged, 1)                             \
  X(t_conv, "s", f64,                                                                              \
    "asymptotic: start of the first dwell interval in the ball; practical: t_settle; NaN if "      \
    "never converged",                                                                             \
    run.t_conv, 1)                                                                                 \
  X(final_qv_norm, "1", f64, "||q_v|| at the end of the run", run.final_qv_norm, 1)                \
  X(final_e_norm, "1", f64, "||e|| at the end of the run", run.final_e_norm, 1)                    \
  X(max_qv_after_conv, "1", f64, "largest ||q_v|| after first convergence; NaN if never",          \
    run.max_qv_after_conv, 1)                                                                      \
  X(sign_flips, "1", i32, "changes of the applied branch of u_hat (45) / Remark 1",                \
    run.sign_flips, 1)                                                                             \
  X(max_V_increase, "1", f64, "largest V(k+1) - V(k) of (50) (Remark 1's V on the minus branch)",  \
    run.max_V_increase, 1)                                                                         \
  X(max_Vp_increase, "1", f64,                                                                     \
    "largest (V'(k+1) - V'(k)) / V'(k) over the steps where V'(k) is above the round-off floor, "  \
    "V' = ||q_v||^2 + (1 - q0)^2 + ||e||^2 / 2 (what (51) differentiates)",                        \
    run.max_Vp_increase, 2)                                                                        \
  X(Vp_increase_ratio, "1", f64,                                                                   \
    "max_Vp_increase / (G dt)^2, G = max(K_omega, (K_v1 + K_v2) sigma_max(A~) / z1*): above 1 V' " \
    "grew beyond O(dt^2)",                                                                         \
    run.Vp_increase_ratio, 2)                                                                      \
  X(lyap_weight_max, "1", f64,                                                                     \
    "c_max = 4 gamma_min lambda0^2 (K_v1 + K_v2) / (z1* K_omega ||m1*||^2), true z1*, ||m1*||: "   \
    "V_c = ||q_v||^2 + (1 - q0)^2 + (c/2)||e||^2 decreases for 0 < c < c_max; NaN where (47) "     \
    "fails",                                                                                       \
    cond.report.lyap_weight_max, 5)                                                                \
  X(max_Vc_increase, "1", f64,                                                                     \
    "largest (V_c(k+1) - V_c(k)) / V_c(k), c = c_max / 2 of the loop as run, over the steps "      \
    "where V_c(k) is above the round-off floor; NaN where (47) fails",                             \
    run.max_Vc_increase, 5)                                                                        \
  X(Vc_increase_ratio, "1", f64,                                                                   \
    "max_Vc_increase / (G dt)^2 (G as for Vp_increase_ratio): above 1 V_c grew beyond O(dt^2)",    \
    run.Vc_increase_ratio, 5)                                                                      \
  X(censored, "1", u8,                                                                             \
    "1 if the run timed out with V still decaying (decay_rate > 1/t_max; under pixel noise, "      \
    "quantization or rendering also decay_rate t_end / 4 > 2 decay_scatter): right-censored, "     \
    "slow rather than stuck",                                                                      \
    run.censored, 5)                                                                               \
  X(in_theorem_scope, "1", u8,                                                                     \
    "the trial is within Theorem 1's assumptions (the paper's law, exact pixels, a frame every "   \
    "period, no latency, saturation, extrinsic error, lens (true or estimated), rejected frame "   \
    "or "                                                                                          \
    "sign flip, dt_gain <= 1; a planar target, vanishing points at infinity)",                     \
    in_theorem_scope, 2)                                                                           \
  X(decay_rate, "1/s", f64, "slope of -ln V over the last quarter of the run", run.decay_rate, 1)  \
  X(decay_scatter, "1", f64,                                                                       \
    "RMS deviation of ln V from decay_rate's line over the last quarter of the run (e-folds)",     \
    run.decay_scatter, 8)                                                                          \
  X(max_pixel_error, "px", f64, "largest ||p_i - p_i*|| over the run", run.max_pixel_error, 1)     \
  X(t_end, "s", f64, "time at which the run stopped", run.t_end, 1)                                \
  X(k_omega, "rad/s", f64, "K_omega (38)", in.gains.k_omega, 1)                                    \
  X(k_v1, "m/s", f64, "K_v1 (41)", in.gains.k_v1, 1)                                               \
  X(k_v2, "m/s", f64, "K_v2 (41)", in.gains.k_v2, 1)                                               \
  X(at11, "1", f64, "A_tilde(1,1) (10)", cond.at11, 1)                                             \
  X(at12, "1", f64, "A_tilde(1,2) (10)", cond.at12, 1)                                             \
  X(at13, "1", f64, "A_tilde(1,3) (10)", cond.at13, 1)                                             \
  X(at22, "1", f64, "A_tilde(2,2) (10)", cond.at22, 1)                                             \
  X(at23, "1", f64, "A_tilde(2,3) (10)", cond.at23, 1)                                             \
  X(alpha_scale, "1", f64, "alpha_hat / alpha (NaN unless calibration by intrinsics)",             \
    in.alpha_scale, 1)                                                                             \
  X(beta_scale, "1", f64, "beta_hat / beta (NaN unless calibration by intrinsics)", in.beta_scale, \
    1)                                                                                             \
  X(phi_offset_deg, "deg", f64, "phi_hat - phi (NaN unless calibration by intrinsics)",            \
    in.phi_offset_deg, 1)                                                                          \
  X(u0_offset_px, "px", f64, "u0_hat - u0 (NaN unless calibration by intrinsics)",                 \
    in.u0_offset_px, 1)                                                                            \
  X(v0_offset_px, "px", f64, "v0_hat - v0 (NaN unless calibration by intrinsics)",                 \
    in.v0_offset_px, 1)                                                                            \
  X(lambda0, "1", f64, "lambda_min(1/2 (A~ + A~')) (47)", cond.report.lambda0, 1)                  \
  X(lambda1, "1", f64, "lambda_max(1/2 (A~ + A~')) (48)", cond.report.lambda1, 1)                  \
  X(eig_min_AtA, "1", f64, "lambda_min(A~' A~)", cond.report.eig_min_AtA, 1)                       \
  X(eig_max_AtA, "1", f64, "lambda_max(A~' A~)", cond.report.eig_max_AtA, 1)                       \
  X(kv1_bound, "m/s", f64, "(49) bound on K_v1 with z1_star_max, m1_star_norm_max",                \
    cond.report.kv1_bound, 1)                                                                      \
  X(kv2_bound, "m/s", f64, "(49) bound on K_v2 with z1_star_max, m1_star_norm_max",                \
    cond.report.kv2_bound, 1)                                                                      \
  X(kv1_bound_true, "m/s", f64, "(49) bound on K_v1 with the true z1*, ||m1*||",                   \
    cond.report.kv1_bound_true, 1)                                                                 \
  X(kv2_bound_true, "m/s", f64, "(49) bound on K_v2 with the true z1*, ||m1*||",                   \
    cond.report.kv2_bound_true, 1)                                                                 \
  X(cond_47, "1", u8, "lambda0 > 0 (47)", cond.report.cond_47, 1)                                  \
  X(cond_49, "1", u8, "(47), (49) with the bounds, and the bounds hold", cond.report.cond_49, 1)   \
  X(cond_49_true, "1", u8, "(47) and (49) with the true z1*, ||m1*||", cond.report.cond_49_true,   \
    1)                                                                                             \
  X(kv_sum_bound, "m/s", f64,                                                                      \
    "the sum condition's (weight 1) bound on K_v1 + K_v2 with the bounds (= kv1_bound)",           \
    cond.report.kv_sum_bound, 2)                                                                   \
  X(kv_sum_bound_true, "m/s", f64,                                                                 \
    "the sum condition's (weight 1) bound on K_v1 + K_v2 with the true z1*, ||m1*||",              \
    cond.report.kv_sum_bound_true, 2)                                                              \
  X(cond_49_sum, "1", u8,                                                                          \
    "(47), K_v1 + K_v2 > kv_sum_bound, and the bounds hold: the sum condition (weight 1)",         \
    cond.report.cond_49_sum, 2)                                                                    \
  X(cond_49_sum_true, "1", u8, "(47) and K_v1 + K_v2 > kv_sum_bound_true",                         \
    cond.report.cond_49_sum_true, 2)                                                               \
  X(bounds_hold, "1", u8, "z1* <= z1_star_max and ||m1*|| <= m1_star_norm_max",                    \
    cond.report.bounds_hold, 1)                                                                    \
  X(init_angle_deg, "deg", f64, "initial rotation angle of R", in.init_angle_deg, 1)               \
  X(init_translation_m, "m", f64, "initial translation offset", in.init_translation_m, 1)          \
  X(init_redraws, "1", i32, "rejected initial poses before a visible one", in.init_redraws, 1)     \
  X(z1_star, "m", f64, "true z1*", cond.z1_star, 1)                                                \
  X(m1_star_norm, "1", f64, "true ||m1*||", cond.m1_star_norm, 1)                                  \
  X(dt_gain, "1", f64,                                                                             \
    "dt (K_v1 + K_v2) sigma_max(A~) / z1*: above ~2 the sampled loop is unstable", cond.dt_gain,   \
    1)                                                                                             \
  X(edge_empirical, "1", f64,                                                                      \
    "boundary search: largest error s at which the loop is not unstable (converged or still "      \
    "decaying at t_max; the first unstable point is within tol above it)",                         \
    edges.empirical, 1)                                                                            \
  X(edge_guaranteed, "1", f64, "boundary search: largest s at which (47)-(49) hold (bounds)",      \
    edges.guaranteed, 1)                                                                           \
  X(edge_guaranteed_true, "1", f64,                                                                \
    "boundary search: largest s at which (47)-(49) hold (true values)", edges.guaranteed_true, 1)  \
  X(edge_censored, "1", u8, "boundary search: not unstable up to the search limit",                \
    edges.censored, 1)                                                                             \
  X(edge_guaranteed_sum, "1", f64,                                                                 \
    "boundary search: largest s at which the sharper condition holds (bounds)",                    \
    edges.guaranteed_sum, 2)                                                                       \
  X(edge_guaranteed_sum_true, "1", f64,                                                            \
    "boundary search: largest s at which the sharper condition holds (true values)",               \
    edges.guaranteed_sum_true, 2)                                                                  \
  X(edge_runs, "1", i32, "boundary search: closed loops used", edges.runs, 1)                      \
  X(edge_slow, "1", f64,                                                                           \
    "boundary search: largest s at which the loop converged within t_max (beyond: still "          \
    "decaying, or unstable)",                                                                      \
    edges.slow, 5)                                                                                 \
  X(edge_guaranteed_47, "1", f64,                                                                  \
    "boundary search: largest s at which (47) holds, lambda0(I + s D) > 0 (closed form, capped "   \
    "at "                                                                                          \
    "the search limit)",                                                                           \
    edges.guaranteed_47, 5)                                                                        \
  X(frame_rate_hz, "Hz", f64, "camera frame rate (0: a frame every control period)",               \
    in.effects.frame_rate_hz, 1)                                                                   \
  X(latency_frames, "1", i32, "frames between capture and use of an image",                        \
    in.effects.latency_frames, 1)                                                                  \
  X(pixel_quantization, "1", u8, "measured pixels rounded to whole pixels", in.pixel_quantization, \
    1)                                                                                             \
  X(v_max, "m/s", f64, "saturation of |v_c| (0: none)", in.effects.v_max, 1)                       \
  X(omega_max, "rad/s", f64, "saturation of |w_c| (0: none)", in.effects.omega_max, 1)             \
  X(extrinsic_rotation_deg, "deg", f64, "camera-to-effector rotation error",                       \
    in.extrinsic_rotation_deg, 1)                                                                  \
  X(extrinsic_lever_arm_m, "m", f64, "camera-to-effector lever-arm error",                         \
    in.extrinsic_lever_arm_m, 1)                                                                   \
  X(distortion_k1, "1", f64, "radial lens distortion k1 of the true camera (scene.distortion)",    \
    in.effects.lens.k1, 3)                                                                         \
  X(distortion_k2, "1", f64, "radial lens distortion k2 of the true camera", in.effects.lens.k2,   \
    3)                                                                                             \
  X(distortion_p1, "1", f64, "tangential lens distortion p1 of the true camera",                   \
    in.effects.lens.p1, 4)                                                                         \
  X(distortion_p2, "1", f64, "tangential lens distortion p2 of the true camera",                   \
    in.effects.lens.p2, 4)                                                                         \
  X(distortion_hat_k1, "1", f64,                                                                   \
    "the controller's lens estimate k1 (calibration.distortion; 0: no correction)",                \
    in.effects.lens_hat.k1, 4)                                                                     \
  X(distortion_hat_k2, "1", f64, "the controller's lens estimate k2", in.effects.lens_hat.k2, 4)   \
  X(distortion_hat_p1, "1", f64, "the controller's lens estimate p1", in.effects.lens_hat.p1, 4)   \
  X(distortion_hat_p2, "1", f64, "the controller's lens estimate p2", in.effects.lens_hat.p2, 4)   \
  X(pixel_noise_px, "px", f64, "Gaussian pixel noise sigma of the trial",                          \
    in.effects.pixel_noise_px, 2)                                                                  \
  X(camera_fx, "px", f64,                                                                          \
    "the true camera's fx, A(1,1) (calibration.from: drawn about the file's)", in.A(0, 0), 7)      \
  X(camera_fy, "px", f64, "the true camera's fy, A(2,2)", in.A(1, 1), 7)                           \
  X(camera_cx, "px", f64, "the true camera's cx, A(1,3)", in.A(0, 2), 7)                           \
  X(camera_cy, "px", f64, "the true camera's cy, A(2,3)", in.A(1, 2), 7)                           \
  X(camera_skew, "px", f64, "the true camera's skew, A(1,2)", in.A(0, 1), 7)                       \
  X(frames_rejected, "1", i64, "frames whose measurement was rejected (bad frames)",               \
    run.frames_rejected, 2)                                                                        \
  X(max_rejected_run, "1", i32, "the longest run of consecutive rejected frames",                  \
    run.max_rejected_run, 2)                                                                       \
  X(t_settle, "s", f64,                                                                            \
    "practical: the time from which the state stays in the ball to t_max; NaN if it does not (or " \
    "asymptotic)",                                                                                 \
    run.t_settle, 2)                                                                               \
  X(t_settle_2pct, "s", f64,                                                                       \
    "the last exit from the 2 % band, ||q_v|| <= 0.02 ||q_v(0)|| and ||e|| <= 0.02 ||e(0)|| (a "   \
    "norm that starts at 0 is not tested); NaN if the run does not end inside it",                 \
    run.t_settle_2pct, 5)                                                                          \
  X(ss_angle_deg_rms, "deg", f64,                                                                  \
    "practical: RMS of the true rotation error angle over the steady window",                      \
    run.steady.angle_deg_rms, 2)                                                                   \
  X(ss_angle_deg_p95, "deg", f64,                                                                  \
    "practical: 95th percentile of the true rotation error angle over the steady window",          \
    run.steady.angle_deg_p95, 2)                                                                   \
  X(ss_e_rms, "1", f64, "practical: RMS of ||e|| over the steady window", run.steady.e_rms, 2)     \
  X(ss_e_p95, "1", f64, "practical: 95th percentile of ||e|| over the steady window",              \
    run.steady.e_p95, 2)                                                                           \
  X(ss_e_bias, "1", f64, "practical: ||mean e|| over the steady window", run.steady.e_bias, 2)     \
  X(ss_pixel_rms, "px", f64,                                                                       \
    "practical: RMS true pixel error of the target points over the steady window",                 \
    run.steady.pixel_rms, 2)                                                                       \
  X(ss_position_mm_p95, "mm", f64,                                                                 \
    "practical: 95th percentile of the camera's position error over the steady window",            \
    run.steady.position_mm_p95, 2)                                                                 \
  X(frac_inside, "1", f64, "practical: fraction of the steady window's frames inside the ball",    \
    run.steady.frac_inside, 2)                                                                     \
  X(init_axis_x, "1", f64, "initial rotation axis u of (21) in F*, x (NaN for no rotation)",       \
    in.init_axis(0), 2)                                                                            \
  X(init_axis_y, "1", f64, "initial rotation axis u of (21) in F*, y", in.init_axis(1), 2)         \
  X(init_axis_z, "1", f64,                                                                         \
    "initial rotation axis u of (21) in F*, z (the optical axis of the desired camera)",           \
    in.init_axis(2), 2)                                                                            \
  X(init_distance_m, "m", f64,                                                                     \
    "orbit: drawn distance to the target centre (0: the desired one; NaN for other models)",       \
    in.orbit.distance_m, 2)                                                                        \
  X(init_polar_deg, "deg", f64, "orbit: drawn polar angle of the line of sight",                   \
    in.orbit.polar_deg, 2)                                                                         \
  X(init_azimuth_deg, "deg", f64, "orbit: drawn azimuth of the line of sight",                     \
    in.orbit.azimuth_deg, 2)                                                                       \
  X(init_roll_deg, "deg", f64, "orbit: drawn roll about the optical axis", in.orbit.roll_deg, 2)   \
  X(init_tilt_deg, "deg", f64, "orbit: drawn tilt of the optical axis off the target centre",      \
    in.orbit.tilt_deg, 2)                                                                          \
  X(feature_excursion_px, "px", f64,                                                               \
    "path: largest distance of a target point from the image centre over the run (Gans et al. "    \
    "2003's feature excursion)",                                                                   \
    run.path.feature_excursion_px, 3)                                                              \
  X(fov_exit, "1", u8, "path: 1 if a target point left the image during the run",                  \
    run.path.fov_exit, 3)                                                                          \
  X(t_fov_exit, "s", f64, "path: first time a target point was outside the image; NaN if never",   \
    run.path.t_fov_exit, 3)                                                                        \
  X(vp_exit, "1", u8,                                                                              \
    "path: 1 if a vanishing point left the image (or went to infinity) during the run",            \
    run.path.vp_exit, 3)                                                                           \
  X(path_length_m, "m", f64, "path: length of the camera centre's path in F*",                     \
    run.path.path_length_m, 3)                                                                     \
  X(path_ratio, "1", f64,                                                                          \
    "path: path_length_m / straight-line distance from the start to the goal position; NaN if "    \
    "they coincide",                                                                               \
    run.path.path_ratio, 3)                                                                        \
  X(line_excursion_m, "m", f64,                                                                    \
    "path: largest distance of the camera centre from the straight segment start-goal",            \
    run.path.line_excursion_m, 3)                                                                  \
  X(retreat_m, "m", f64,                                                                           \
    "path: largest depth of the target centre along the optical axis beyond both the start and "   \
    "the goal depth (0: none; Gans et al. 2003's camera retreat)",                                 \
    run.path.retreat_m, 3)                                                                         \
  X(rotation_travelled_deg, "deg", f64,                                                            \
    "path: total rotation travelled, the sum of the geodesic angles between consecutive "          \
    "orientations",                                                                                \
    run.path.rotation_travelled_deg, 3)                                                            \
  X(rotation_ratio, "1", f64,                                                                      \
    "path: rotation_travelled_deg / the initial rotation angle; NaN at angle 0",                   \
    run.path.rotation_ratio, 3)                                                                    \
  X(peak_v, "m/s", f64, "path: largest ||v_c|| commanded", run.path.peak_v, 3)                     \
  X(peak_omega, "rad/s", f64, "path: largest ||w_c|| commanded", run.path.peak_omega, 3)           \
  X(rho_local, "1", f64,                                                                           \
    "spectral radius of the noise-free loop linearised at its equilibrium over one camera frame "  \
    "(hold, frame period, latency ring, measurement, law); < 1: locally stable; NaN with "         \
    "vanishing landmarks at a distance <= z1* (scene.vanishing_distance_m: not differentiable)",   \
    local.rho, 5)                                                                                  \
  X(decay_rate_local, "1/s", f64,                                                                  \
    "decay rate of V that rho_local predicts, -2 ln(rho_local) / frame period (cf. decay_rate)",   \
    local.decay_rate, 5)                                                                           \
  X(gain_scale, "1", f64,                                                                          \
    "the factor on the law's K_omega, K_v1, K_v2 (simulation.gain_protocol; 1: shared)",           \
    local.gain_scale, 8)                                                                           \
  X(parallax_R_hat_bias, "1", f64,                                                                 \
    "||R_hat - R_hat_inf||_F at the initial pose without noise: the vanishing features' parallax " \
    "(R_hat_inf: exact directions; 0 at infinite distance)",                                       \
    parallax.R_hat_bias, 7)                                                                        \
  X(parallax_angle_bias_deg, "deg", f64,                                                           \
    "theta_hat - theta_hat_inf (29) at the initial pose without noise: the rotation angle the "    \
    "parallax adds to the reading (0 at infinite distance)",                                       \
    parallax.angle_bias_deg, 7)                                                                    \
  X(vanishing_distance_m, "m", f64,                                                                \
    "distance of the vanishing features from the desired camera (scene.vanishing_distance_m; "     \
    "inf: exact directions)",                                                                      \
    in.effects.vanishing_distance_m, 7)                                                            \
  X(target_plane_rms_m, "m", f64,                                                                  \
    "RMS distance of the target points to their best-fit plane (0: planar; scene.planar)",         \
    cond.target_plane_rms_m, 7)                                                                    \
  X(target_plane_rms_rel, "1", f64,                                                                \
    "target_plane_rms_m over the target points' mean depth in the desired view",                   \
    cond.target_plane_rms_rel, 7)                                                                  \
  X(outlier_rate, "1", f64,                                                                        \
    "probability that a pixel of a frame is a gross error (simulation.outliers.rate)",             \
    in.effects.outlier_rate, 8)                                                                    \
  X(outlier_magnitude_px, "px", f64,                                                               \
    "length of a gross error's displacement (simulation.outliers.magnitude_px)",                   \
    in.effects.outlier_magnitude_px, 8)                                                            \
  X(outliers_drawn, "1", i64,                                                                      \
    "target and vanishing pixels displaced by gross errors over the run (simulation.outliers)",    \
    run.outliers, 8)                                                                               \
  X(decomposition_switches, "1", f64,                                                              \
    "frames at which the law's homography decomposition took another solution than the one "       \
    "continuing the previous frame's (pbvs, 2half_d); NaN for a law that decomposes nothing",      \
    run.decomposition_switches, 8)

namespace {
// Each sampled parameter's name (sampled_parameters.hpp) is a column (a compile error otherwise).
namespace column_id {
enum : int {
#define X(n, u, t, d, field, since) n,
  VSROBUST_COLUMNS(X)
#undef X
};
}  // namespace column_id
#define X(n, slot, key, dist, applies, stage, field, rule) column_id::n,
[[maybe_unused]] constexpr int kSampledParameterColumns[] = {VSROBUST_SAMPLED_PARAMETERS(X)};
#undef X
}  // namespace

namespace {
template <class T>
double to_column(T v) {
  if constexpr (std::is_enum_v<T>)
    return static_cast<double>(static_cast<int>(v));
  else
    return static_cast<double>(v);
}
template <class T>
void from_column(T& field, double v) {
  if constexpr (std::is_enum_v<T>)
    field = static_cast<T>(static_cast<int>(v));
  else
    field = static_cast<T>(v);
}
}  // namespace

const std::vector<Column>& trial_columns() {
  static const std::vector<Column> cols = {
#define X(n, u, t, d, field, since) {#n, u, ColumnType::t, d, since},
      VSROBUST_COLUMNS(X)
#undef X
  };
  return cols;
}

int column_index(const std::string& name) {
  const auto& cols = trial_columns();
  for (std::size_t i = 0; i < cols.size(); ++i)
    if (name == cols[i].name) return static_cast<int>(i);
  return -1;
}

std::vector<std::string> column_code_names(const std::string& column) {
  if (column == "status") return enum_names<Status>();
  if (column == "controller") return enum_names<ControllerKind>();
  return {};
}

std::string column_code_name(const std::string& column, double code) {
  const std::vector<std::string> names = column_code_names(column);
  return code >= 0 && code < static_cast<double>(names.size())
             ? names[static_cast<std::size_t>(code)]
             : "?";
}

double column_value(const TrialRow& r, std::size_t i) {
  std::size_t j = 0;
#define X(n, u, t, d, field, since) \
  if (j++ == i) return to_column(r.field);
  VSROBUST_COLUMNS(X)
#undef X
  return std::nan("");
}

void set_column_value(TrialRow& r, std::size_t i, double v) {
  std::size_t j = 0;
#define X(n, u, t, d, field, since) \
  if (j++ == i) {                   \
    from_column(r.field, v);        \
    return;                         \
  }
  VSROBUST_COLUMNS(X)
#undef X
}

TrialConditions trial_conditions(const Experiment& e, const TrialInputs& in) {
  TrialConditions c;
  const Matrix3d A_tilde = calibration_error(in.A_hat, in.A);  // (10), the trial's true camera
  c.at11 = A_tilde(0, 0);
  c.at12 = A_tilde(0, 1);
  c.at13 = A_tilde(0, 2);
  c.at22 = A_tilde(1, 1);
  c.at23 = A_tilde(1, 2);
  const Points x_star = points_in_desired(e.scene);
  const Vector3d x1_star = x_star[e.scene.regulated_point];
  c.z1_star = x1_star.z();
  double mean_depth = 0;
  for (const auto& x : x_star) mean_depth += x.z();
  mean_depth /= x_star.size();
  c.target_plane_rms_m = plane_rms_distance(e.scene.O);
  c.target_plane_rms_rel = c.target_plane_rms_m / mean_depth;
  c.m1_star_norm = normalise(x1_star).norm();
  c.report = check_conditions(A_tilde, in.gains, e.bounds, c.z1_star, c.m1_star_norm);
  // The loop is sampled at the frame period T with L frames of latency: x_{j+1} = x_j - g x_{j-L},
  // g = T (K_v1 + K_v2) sigma_max(A~) / z1*, stable iff g < 2 sin(pi / (2 (2L + 1))) (2 for L = 0).
  // dt_gain = 2 g / that limit: 2 at the edge of stability whatever the latency.
  const double T = e.simulation.dt * static_cast<double>(frame_period_steps(
                                         in.effects.frame_rate_hz, e.simulation.dt));
  c.dt_gain = T * (in.gains.k_v1 + in.gains.k_v2) * std::sqrt(c.report.eig_max_AtA) / c.z1_star;
  const int L = in.effects.latency_frames;
  if (L > 0) c.dt_gain *= 2.0 / (2.0 * elementary::sin(kPi / (2.0 * (2 * L + 1))));
  return c;
}

TrialRow condition_row(const Experiment& e, const TrialInputs& in) {
  TrialRow row;
  row.trial = in.trial;
  row.in = in;
  row.cond = trial_conditions(e, in);
  return row;
}

bool in_theorem_scope(const Experiment& e, const TrialRow& row) {
  // The sampled parameters' rules (noise, frame rate, latency, saturation, extrinsics, lenses:
  // VSROBUST_SAMPLED_PARAMETERS), then what is not a sampled parameter.
  return control_law(row.controller).paper_law &&
         parameters_in_scope(e, row.in, sampled_parameters()) && !row.in.pixel_quantization &&
         row.in.effects.robot.ideal() && row.cond.target_plane_rms_m == 0.0 &&
         row.run.frames_rejected == 0 && row.run.sign_flips == 0 && row.cond.dt_gain <= 1.0;
}

namespace {
// The row of a trial before its run: the inputs, the conditions, the controller; for a trial
// whose initial pose cannot start (TrialInputs::pose_visible), its status not_started: not
// run. Returns whether the trial is to be run.
bool start_row(const Experiment& e, const TrialInputs& in, ControllerKind controller,
               TrialRow& row) {
  row = condition_row(e, in);
  row.controller = controller;
  if (in.pose_visible) return true;
  row.run.status = Status::not_started;
  row.run.converged = false;
  row.run.t_conv = row.run.final_qv_norm = row.run.final_e_norm = row.run.max_qv_after_conv = kNaN;
  row.run.decay_rate = row.run.decay_scatter = row.run.max_pixel_error = kNaN;
  return false;
}

// The trial's loop linearised at its equilibrium (noise off): the row's rho_local columns.
// NaN for vanishing landmarks at or nearer than the regulated point (D <= z1*): the reading
// (29) of an R_hat that the parallax makes unlike a rotation is not differentiable at the goal,
// and the finite-difference Jacobian depends on its probe (docs/scenes.md, "Landmarks at a
// finite distance").
LocalColumns local_columns(const LoopSetup& L, double gain_scale) {
  if (!L.x_v_star.empty() && L.effects.vanishing_distance_m <= L.z1_star) {
    LocalColumns c;
    c.gain_scale = gain_scale;
    return c;
  }
  const LocalStability ls = local_stability(L);
  return {ls.rho, ls.decay_rate, gain_scale};
}

// The parallax columns: the noise-free frame at the initial pose measured with the landmarks
// and with exact directions (the same loop otherwise).
ParallaxColumns parallax_columns(const LoopSetup& L, const RelativePose& pose) {
  if (L.x_v_star.empty()) return {};
  LoopSetup L_inf = L;
  L_inf.x_v_star.clear();
  const std::optional<Measurement> m = exact_frame(L, pose), m_inf = exact_frame(L_inf, pose);
  if (!m || !m_inf) return {kNaN, kNaN};
  const auto angle = [](const Matrix3d& R_hat) {  // 2 asin(||q_hat_v||) (29)
    return 2.0 * elementary::asin(std::min(1.0, estimate_quaternion(R_hat).half_chord));
  };
  return {(m->R_hat - m_inf->R_hat).norm(), rad2deg(angle(m->R_hat) - angle(m_inf->R_hat))};
}
}  // namespace

LoopSetup trial_setup(const Experiment& e, const TrialInputs& in, ControllerKind controller,
                      double* gain_scale) {
  const Scene scene = trial_scene(e, in);
  const auto setup = [&](ControllerKind law, double scale) {
    const bool calibrated = control_law(law).calibrated;
    const Matrix3d& A_hat = calibrated ? in.A : in.A_hat;
    LoopEffects fx = in.effects;
    if (calibrated) fx.lens_hat = fx.lens;
    const Gains g{scale * in.gains.k_omega, scale * in.gains.k_v1, scale * in.gains.k_v2};
    return make_loop_setup(scene, A_hat, g, e.simulation, fx, law,
                           NoiseKey{e.seed, static_cast<std::uint64_t>(in.stream)});
  };
  double scale = 1;
  if (e.simulation.gain_protocol == GainProtocol::matched_local &&
      !control_law(controller).paper_law) {
    // The quaternion law's rate on this trial is the target (docs/laws.md, "The gain protocol").
    const double target = local_stability(setup(ControllerKind::quaternion, 1.0)).decay_rate;
    scale = match_decay_rate([&](double c) { return setup(controller, c); }, target).scale;
  }
  if (gain_scale != nullptr) *gain_scale = scale;
  return setup(controller, scale);
}

TrialRow simulate_trial(const Experiment& e, const TrialInputs& in, ControllerKind controller,
                        Trajectory* trajectory) {
  TrialRow row;
  if (!start_row(e, in, controller, row)) return row;
  double scale = 1;
  const LoopSetup L = trial_setup(e, in, controller, &scale);
  row.local = local_columns(L, scale);
  row.parallax = parallax_columns(L, in.pose);
  row.run = simulate(L, in.pose, trajectory, e.record.every);
  row.in_theorem_scope = in_theorem_scope(e, row);
  return row;
}

namespace {
// The rows of a block as a source of trials for the loop's lanes, drawn from a counter the
// threads share; a setup lives from its draw until its run is done.
class RowSource : public detail::LaneSource {
 public:
  RowSource(const Experiment& e, const TrialSampler& sampler, std::int64_t first,
            std::atomic<std::int64_t>& next_row, std::int64_t end, TrialRow* rows,
            const std::atomic<bool>* stop)
      : e_(e),
        sampler_(sampler),
        first_(first),
        next_(next_row),
        end_(end),
        rows_(rows),
        nc_(static_cast<std::int64_t>(e.controllers.size())),
        stop_(stop) {}
  bool next(const LoopSetup*& setup, RelativePose& pose, std::size_t& id) override {
    for (;;) {
      if (stop_ && stop_->load()) return false;  // before the draw: every row drawn is run
      const std::int64_t j = next_.fetch_add(1, std::memory_order_relaxed);
      if (j >= end_) return false;
      const TrialInputs in = sampler_.sample(first_ + j / nc_);
      const ControllerKind c = e_.controllers[static_cast<std::size_t>(j % nc_)];
      if (!start_row(e_, in, c, rows_[j])) continue;
      auto& slot = live_[j];
      double scale = 1;
      slot = std::make_unique<LoopSetup>(trial_setup(e_, in, c, &scale));
      rows_[j].local = local_columns(*slot, scale);
      rows_[j].parallax = parallax_columns(*slot, in.pose);
      setup = slot.get();
      pose = in.pose;
      id = static_cast<std::size_t>(j);
      return true;
    }
  }
  void done(std::size_t id, const RunResult& result) override {
    TrialRow& row = rows_[id];
    row.run = result;
    row.in_theorem_scope = in_theorem_scope(e_, row);
    live_.erase(static_cast<std::int64_t>(id));
  }

 private:
  const Experiment& e_;
  const TrialSampler& sampler_;
  std::int64_t first_;
  std::atomic<std::int64_t>& next_;
  std::int64_t end_;
  TrialRow* rows_;
  std::int64_t nc_;
  const std::atomic<bool>* stop_;
  std::map<std::int64_t, std::unique_ptr<LoopSetup>> live_;
};
}  // namespace

void simulate_rows(const Experiment& e, const TrialSampler& sampler, std::int64_t first,
                   std::atomic<std::int64_t>& next_row, std::int64_t end, TrialRow* rows,
                   const std::atomic<bool>* stop) {
  RowSource source(e, sampler, first, next_row, end, rows, stop);
  detail::simulate_lanes(source);
}

BoundaryOutcome boundary_outcome(const TrialRow& row) {
  // The loop as simulated, linearised at its equilibrium, unstable there: whatever the run did
  // from its start, the point is not stable (a converged run with rho_local > 1 is a bug the
  // summary flags; a slow one may still be on its way out).
  if (row.local.rho >= 1.0) return BoundaryOutcome::unstable;
  if (row.run.converged) return BoundaryOutcome::converged;
  if (row.run.censored) return BoundaryOutcome::slow;
  // Diverged, lost, stuck, numerical, depth, fov, degenerate.
  return BoundaryOutcome::unstable;
}

namespace {
// The boundary search of trial k: bisection along its direction for the converging edge
// (edge_slow), then from there for the stable edge (edge_empirical), each closed loop run
// once (a bisection point seen before is looked up); the guaranteed edges. The row describes
// the trial at its empirical edge.
TrialRow boundary_trial(const Experiment& e, const TrialSampler& sampler, std::int64_t k,
                        ControllerKind controller) {
  const TrialInputs base = sampler.sample(k);
  const double hi = boundary_limit(e, k), tol = e.boundary.tol;
  int bisections = 0, cond_evals = 0;
  bool censored = false, c0 = false, c1 = false;
  std::map<double, TrialRow> loops;
  auto loop_at = [&](double s) -> const TrialRow& {
    auto it = loops.find(s);
    if (it == loops.end())
      it = loops.emplace(s, simulate_trial(e, boundary_inputs(e, base, k, s), controller)).first;
    return it->second;
  };
  auto outcome = [&](double s) { return boundary_outcome(loop_at(s)); };
  const double slow = largest_true(
      [&](double s) { return outcome(s) == BoundaryOutcome::converged; }, hi, tol, bisections, c0);
  const double empirical =
      largest_true([&](double s) { return outcome(s) != BoundaryOutcome::unstable; }, slow, hi, tol,
                   bisections, censored);
  auto holds = [&](bool ConditionReport::*cond) {
    return largest_true(
        [&](double s) { return trial_conditions(e, boundary_inputs(e, base, k, s)).report.*cond; },
        hi, tol, cond_evals, c1);
  };
  const std::optional<Matrix3d> D = boundary_direction(e, k);
  const double guaranteed_47 = D ? std::min(hi, lambda0_edge(*D))
                                 : holds(&ConditionReport::cond_47);  // capped like the rest
  TrialRow row = loop_at(empirical);
  row.edges.empirical = empirical;
  row.edges.slow = slow;
  row.edges.guaranteed_47 = guaranteed_47;
  row.edges.guaranteed = holds(&ConditionReport::cond_49);
  row.edges.guaranteed_true = holds(&ConditionReport::cond_49_true);
  row.edges.guaranteed_sum = holds(&ConditionReport::cond_49_sum);
  row.edges.guaranteed_sum_true = holds(&ConditionReport::cond_49_sum_true);
  row.edges.censored = censored;
  row.edges.runs = static_cast<int>(loops.size());
  return row;
}
}  // namespace

TrialRow run_trial(const Experiment& e, const TrialSampler& sampler, std::int64_t k,
                   Trajectory* trajectory, ControllerKind controller) {
  if (e.sampler == SamplerKind::boundary) return boundary_trial(e, sampler, k, controller);
  return simulate_trial(e, sampler.sample(k), controller, trajectory);
}

const char* column_dtype(ColumnType t) {
  switch (t) {
    case ColumnType::i64:
      return "int64";
    case ColumnType::i32:
      return "int32";
    case ColumnType::u8:
      return "uint8";
    case ColumnType::f64:
      return "float64";
  }
  return "?";
}

}  // namespace vsrobust
