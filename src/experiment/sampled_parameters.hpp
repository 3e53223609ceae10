#pragma once
// Every quantity of an experiment that may be a distribution, declared once: one row of
// VSROBUST_SAMPLED_PARAMETERS (below; made a table in sampled_parameters.cpp) gives its name (its
// sampler dimension and its column of /trials), its explicit place in the draw order, its
// experiment key, the distribution it draws from, when the experiment draws it, where the drawn
// value goes in TrialInputs and Theorem 1's rule on that value. sampled_dimensions, TrialSampler's
// draws and in_theorem_scope read the table; nothing else lists the parameters
// (docs/architecture.md, "Adding a sampled parameter").
#include <string>
#include <vector>

#include "vsrobust/sampling.hpp"

// The sampled parameters (sampled_parameters.hpp): one row each, in slot order.
//   X(name = column, slot, key, distribution (of Experiment e), applies, stage, TrialInputs
//     field it is drawn into, Theorem 1's rule on it)
// The slots are the draw order of every experiment file written so far: do not renumber; a new
// parameter takes the next slot (docs/architecture.md).
#define VSROBUST_SAMPLED_PARAMETERS(X)                                                             \
  X(alpha_scale, 0, "/calibration/alpha_scale", calibration.alpha_scale, intrinsics, inputs,       \
    alpha_scale, any_value)                                                                        \
  X(beta_scale, 1, "/calibration/beta_scale", calibration.beta_scale, own_beta, inputs,            \
    beta_scale, any_value)                                                                         \
  X(phi_offset_deg, 2, "/calibration/phi_offset_deg", calibration.phi_offset_deg, intrinsics,      \
    inputs, phi_offset_deg, any_value)                                                             \
  X(u0_offset_px, 3, "/calibration/u0_offset_px", calibration.u0_offset_px, intrinsics, inputs,    \
    u0_offset_px, any_value)                                                                       \
  X(v0_offset_px, 4, "/calibration/v0_offset_px", calibration.v0_offset_px, intrinsics, inputs,    \
    v0_offset_px, any_value)                                                                       \
  X(at11, 5, "/calibration/A_tilde/a11", calibration.a11, A_tilde_mode, inputs,                    \
    A_tilde_drawn(0, 0), any_value)                                                                \
  X(at12, 6, "/calibration/A_tilde/a12", calibration.a12, A_tilde_mode, inputs,                    \
    A_tilde_drawn(0, 1), any_value)                                                                \
  X(at13, 7, "/calibration/A_tilde/a13", calibration.a13, A_tilde_mode, inputs,                    \
    A_tilde_drawn(0, 2), any_value)                                                                \
  X(at22, 8, "/calibration/A_tilde/a22", calibration.a22, A_tilde_mode, inputs,                    \
    A_tilde_drawn(1, 1), any_value)                                                                \
  X(at23, 9, "/calibration/A_tilde/a23", calibration.a23, A_tilde_mode, inputs,                    \
    A_tilde_drawn(1, 2), any_value)                                                                \
  X(k_omega, 10, "/gains/k_omega", gains.k_omega, always, inputs, gains.k_omega, any_value)        \
  X(k_v1, 11, "/gains/k_v1", gains.k_v1, always, inputs, gains.k_v1, any_value)                    \
  X(k_v2, 12, "/gains/k_v2", gains.k_v2, always, inputs, gains.k_v2, any_value)                    \
  X(pixel_noise_px, 13, "/simulation/pixel_noise_px", effects.pixel_noise_px, always, inputs,      \
    effects.pixel_noise_px, zero)                                                                  \
  X(frame_rate_hz, 14, "/simulation/frame_rate_hz", effects.frame_rate_hz, always, inputs,         \
    effects.frame_rate_hz, frame_every_period)                                                     \
  X(latency_frames, 15, "/simulation/latency_frames", effects.latency_frames, always, inputs,      \
    effects.latency_frames, zero)                                                                  \
  X(v_max, 16, "/simulation/v_max", effects.v_max, always, inputs, effects.v_max, zero)            \
  X(omega_max, 17, "/simulation/omega_max", effects.omega_max, always, inputs, effects.omega_max,  \
    zero)                                                                                          \
  X(extrinsic_rotation_deg, 18, "/extrinsic/rotation_deg", extrinsic.rotation_deg, always, inputs, \
    extrinsic_rotation_deg, zero)                                                                  \
  X(extrinsic_lever_arm_m, 19, "/extrinsic/lever_arm_m", extrinsic.lever_arm_m, always, inputs,    \
    extrinsic_lever_arm_m, zero)                                                                   \
  X(distortion_k1, 20, "/scene/distortion/k1", distortion.k1, always, inputs, effects.lens.k1,     \
    zero)                                                                                          \
  X(distortion_k2, 21, "/scene/distortion/k2", distortion.k2, always, inputs, effects.lens.k2,     \
    zero)                                                                                          \
  X(init_angle_deg, 22, "/initial_pose/rotation_angle_deg", initial_pose.rotation_angle_deg,       \
    about_centre, pose, init_angle_deg, any_value)                                                 \
  X(init_translation_m, 23, "/initial_pose/translation_offset_m",                                  \
    initial_pose.translation_offset_m, about_centre, pose, init_translation_m, any_value)          \
  X(init_distance_m, 24, "/initial_pose/distance_m", initial_pose.distance_m, orbit, pose,         \
    orbit.distance_m, any_value)                                                                   \
  X(init_polar_deg, 25, "/initial_pose/polar_deg", initial_pose.polar_deg, orbit, pose,            \
    orbit.polar_deg, any_value)                                                                    \
  X(init_azimuth_deg, 26, "/initial_pose/azimuth_deg", initial_pose.azimuth_deg, orbit, pose,      \
    orbit.azimuth_deg, any_value)                                                                  \
  X(init_roll_deg, 27, "/initial_pose/roll_deg", initial_pose.roll_deg, orbit, pose,               \
    orbit.roll_deg, any_value)                                                                     \
  X(init_tilt_deg, 28, "/initial_pose/tilt_deg", initial_pose.tilt_deg, orbit, pose,               \
    orbit.tilt_deg, any_value)                                                                     \
  X(distortion_p1, 29, "/scene/distortion/p1", distortion.p1, always, inputs, effects.lens.p1,     \
    zero)                                                                                          \
  X(distortion_p2, 30, "/scene/distortion/p2", distortion.p2, always, inputs, effects.lens.p2,     \
    zero)                                                                                          \
  X(distortion_hat_k1, 31, "/calibration/distortion/k1", calibration.distortion.k1, always,        \
    inputs, effects.lens_hat.k1, zero)                                                             \
  X(distortion_hat_k2, 32, "/calibration/distortion/k2", calibration.distortion.k2, always,        \
    inputs, effects.lens_hat.k2, zero)                                                             \
  X(distortion_hat_p1, 33, "/calibration/distortion/p1", calibration.distortion.p1, always,        \
    inputs, effects.lens_hat.p1, zero)                                                             \
  X(distortion_hat_p2, 34, "/calibration/distortion/p2", calibration.distortion.p2, always,        \
    inputs, effects.lens_hat.p2, zero)                                                             \
  X(camera_fx, 35, "/calibration/camera/fx", calibration.camera.fx, from_file, inputs, A(0, 0),    \
    any_value)                                                                                     \
  X(camera_fy, 36, "/calibration/camera/fy", calibration.camera.fy, from_file, inputs, A(1, 1),    \
    any_value)                                                                                     \
  X(camera_cx, 37, "/calibration/camera/cx", calibration.camera.cx, from_file, inputs, A(0, 2),    \
    any_value)                                                                                     \
  X(camera_cy, 38, "/calibration/camera/cy", calibration.camera.cy, from_file, inputs, A(1, 2),    \
    any_value)                                                                                     \
  X(camera_skew, 39, "/calibration/camera/skew", calibration.camera.skew, from_file, inputs,       \
    A(0, 1), any_value)                                                                            \
  X(vanishing_distance_m, 40, "/scene/vanishing_distance_m", vanishing_distance_m, always, inputs, \
    effects.vanishing_distance_m, infinite)                                                        \
  X(outlier_rate, 41, "/simulation/outliers/rate", effects.outliers.rate, always, inputs,          \
    effects.outlier_rate, zero)                                                                    \
  X(outlier_magnitude_px, 42, "/simulation/outliers/magnitude_px", effects.outliers.magnitude_px,  \
    always, inputs, effects.outlier_magnitude_px, any_value)

namespace vsrobust {

struct SampledParameter {
  /// Drawn with the calibration, gains and loop effects, or with the initial pose (the latter
  /// not when sample_at is asked for no pose).
  enum class Stage { inputs, pose };
  const char* name;  // its dimension and its column of /trials
  // Its place in the draw order: the unit point's coordinates are the experiment's sampled
  // parameters in slot order. Unique and dense from 0; a new parameter takes the next slot, so
  // that an experiment without it draws what it drew before and one with it draws every other
  // quantity as it would without it.
  int slot;
  const char* key;  // its experiment key, as a JSON path
  const Distribution& (*distribution)(const Experiment& e);
  bool (*applies)(const Experiment& e);  // does the experiment draw it (mode, pose model)?
  Stage stage;
  void (*store)(TrialInputs& in, double value);  // where the drawn value goes
  double (*load)(const TrialInputs& in);         // and back
  // Theorem 1's rule on the trial's value (docs/theory.md): true for the calibration, gains
  // and initial pose (the theorem is about them), "is zero" for a real-loop effect.
  bool (*in_scope)(const Experiment& e, double value);
};

/// The table, in slot order (checked on first use: a bad table throws std::logic_error).
const std::vector<SampledParameter>& sampled_parameters();

/// Empty, or what is wrong with a table: a name twice, or slots not unique and dense from 0.
std::string check_parameter_table(const std::vector<SampledParameter>& parameters);

/// The table's parameters that experiment e samples (applies, and a distribution that is not
/// fixed), in slot order: the coordinates of the unit point.
std::vector<Dimension> sampled_dimensions(const Experiment& e,
                                          const std::vector<SampledParameter>& parameters);

/// The draws of one stage at unit point u (its coordinates in sampled_dimensions order), each
/// stored into `in`: a sampled parameter its distribution's quantile, a fixed one its value;
/// a parameter the experiment does not draw leaves `in` as it is.
void draw_parameters(const std::vector<SampledParameter>& parameters, const Experiment& e,
                     const std::vector<double>& u, SampledParameter::Stage stage, TrialInputs& in);

/// Every parameter's Theorem 1 rule holds at the trial's values.
bool parameters_in_scope(const Experiment& e, const TrialInputs& in,
                         const std::vector<SampledParameter>& parameters);

}  // namespace vsrobust
