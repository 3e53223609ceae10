#pragma once
// From an experiment and a trial index to that trial's parameters: the sampled calibration
// (A_hat), gains and initial pose. Trial k's values depend on (seed, k) and the experiment
// alone (counter-based random numbers; LHS permutations and Sobol points are computed from
// k, never from a sequence), so any trial can be reproduced on its own.
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "vsrobust/experiment.hpp"

namespace vsrobust {

/// The version of the sampling scheme: which draws trial k of an experiment gets for its
/// seed. Raise it with any change that gives some (seed, k, experiment) other values; it
/// enters config_hash (sweep_provenance()), so --resume refuses to continue a file whose
/// rows were drawn by another scheme.
// 2: under fov = "ignore" a draw with no visible redraw starts (it was not run before).
inline constexpr int kSamplingScheme = 2;

/// The sampled values of an orbit pose (experiment keys initial_pose.distance_m, ...).
struct OrbitDraw {
  double distance_m = 0, polar_deg = 0, azimuth_deg = 0, roll_deg = 0, tilt_deg = 0;
};

/// The orbit model's pose: the camera at distance_m (0: the desired distance) from the target
/// centre c, its line of sight to c at polar_deg from the desired one (azimuth_deg about it),
/// the desired orientation carried along by the smallest rotation, rolled by roll_deg about the
/// line of sight and tilted off it by tilt_deg in the direction 2 pi tilt_direction_u.
RelativePose orbit_pose(const Scene& scene, const OrbitDraw& o, double tilt_direction_u);

/// What trial k is run at: the sampled calibration (A_hat), gains, initial pose and loop
/// effects, and the sampled values as the results file records them.
struct TrialInputs {
  std::int64_t trial = 0;
  // The index the trial's other random draws are keyed by (the initial pose's axis and
  // direction, the extrinsic error's directions, the pixel noise): the trial index, except for
  // the points sampler, whose every trial takes those of points.stream_trial.
  std::int64_t stream = 0;
  // The true camera of the trial: the scene's A, except under calibration.from, where its
  // entries are drawn (calibration.camera) around the file's.
  Matrix3d A = Matrix3d::Identity();
  Matrix3d A_hat = Matrix3d::Identity();
  // calibration.A_tilde's entries (10) as drawn, from which A_hat is computed; I in the other
  // calibration modes (TrialConditions has every mode's A_tilde, from A_hat).
  Matrix3d A_tilde_drawn = Matrix3d::Identity();
  Gains gains;
  RelativePose pose;
  double init_angle_deg = 0, init_translation_m = 0;
  Vector3d init_axis = Vector3d::Constant(kNaN);     // u of (21), in F*
  OrbitDraw orbit = {kNaN, kNaN, kNaN, kNaN, kNaN};  // the orbit model's draws (NaN otherwise)
  int init_redraws = 0;  // rejected draws before a visible one (max_redraws: none was)
  // false when the pose cannot start (start_problem: no visible draw within max_redraws under
  // fov = "fail", a feature behind the camera, an explicit pose that cannot start): the trial
  // is not simulated (status not_started)
  bool pose_visible = true;
  // The intrinsic scale factors used (NaN when calibration is not given by intrinsics).
  double alpha_scale = 0, beta_scale = 0, phi_offset_deg = 0, u0_offset_px = 0, v0_offset_px = 0;
  // Real-loop effects of this trial, and the sampled magnitudes of the extrinsic error.
  LoopEffects effects;
  double extrinsic_rotation_deg = 0, extrinsic_lever_arm_m = 0;
  bool pixel_quantization = false;  // simulation.pixel_quantization, recorded with the row
};

/// Is every target point in front of the camera (z > depth_min) and inside the image, and
/// every vanishing point in front and inside the image, at this relative pose?
/// With a lens, "inside the image" is the image the lens delivers (distort_pixel with the
/// scene's A); a zero lens is the pinhole test, as before the lens existed.
/// The vanishing features are directions, or landmarks at vanishing_distance_m
/// (vanishing_landmarks) when it is finite.
bool all_features_visible(const Scene& scene, const RelativePose& pose, double depth_min,
                          const Lens& lens = {},
                          double vanishing_distance_m = std::numeric_limits<double>::infinity());

/// Why a closed loop cannot start at this pose, naming the first feature that stops it (e.g.
/// "target point 2 at pixel (652.3, 240.1), outside the 640 x 480 image"); nullopt when it can.
/// Every target point must be in front of the camera (z > depth_min) and every vanishing point
/// in front (z > 0); with in_image (fov = "fail") every feature inside the image too, the image
/// the lens delivers (all_features_visible is !start_problem(..., true)).
std::optional<std::string> start_problem(
    const Scene& scene, const RelativePose& pose, double depth_min, const Lens& lens, bool in_image,
    double vanishing_distance_m = std::numeric_limits<double>::infinity());

/// A bijection of [0, n) keyed by (seed, dim): a 4-round Feistel network with cycle walking.
std::uint64_t permute_index(std::uint64_t k, std::uint64_t n, std::uint64_t seed,
                            std::uint64_t dim);

/// Point k (k = 0, 1, ...) of the d-dimensional Sobol sequence with Joe-Kuo direction
/// numbers (Boost.Random), skipping the all-zero point; `shift` (one 64-bit word per
/// dimension, or empty) is a random digital shift (XOR) that scrambles the sequence.
std::vector<double> sobol_point(std::uint64_t k, std::size_t d,
                                const std::vector<std::uint64_t>& shift);

/// Saltelli's scheme on scrambled Sobol points: trial k is row j = k mod (d + 2) of group
/// g = k div (d + 2), where the 2d-dimensional Sobol point g gives A (its first d coordinates)
/// and B (the last d): j = 0 is A, j = 1 is B, j = 2 + i is A with coordinate i from B.
std::vector<double> saltelli_point(std::uint64_t k, std::size_t d,
                                   const std::vector<std::uint64_t>& shift);

/// The scene a trial sees: the experiment's, with the trial's true camera in.A.
Scene trial_scene(const Experiment& e, const TrialInputs& in);

class TrialSampler {
 public:
  explicit TrialSampler(const Experiment& e);
  /// Number of trials: the experiment's; for grid (when not given) the number of cells; for
  /// saltelli, trials base points times (d + 2).
  std::int64_t trials() const { return trials_; }
  std::size_t dimensions() const { return dims_.size(); }
  const std::vector<std::string>& dimension_names() const { return names_; }
  /// The sampler's point in (0, 1)^d for trial k (before the distributions' quantiles).
  std::vector<double> unit_point(std::int64_t k) const;
  TrialInputs sample(std::int64_t k) const;
  /// Trial k's inputs at a given point u of (0, 1)^d (the distributions' quantiles of its
  /// coordinates, in dimension_names() order) with its other draws keyed by `stream`:
  /// sample(k) is sample_at(k, unit_point(k), k) (points: stream points.stream_trial). A point
  /// of the unit cube is a trial. Without `with_pose` the initial pose is not drawn (the
  /// calibration, gains and loop effects only: what (47)-(49) need).
  TrialInputs sample_at(std::int64_t k, const std::vector<double>& u, std::int64_t stream,
                        bool with_pose = true) const;

 private:
  const Experiment& e_;
  std::vector<const Distribution*> dims_;
  std::vector<std::string> names_;
  std::vector<std::uint64_t> shift_;    // Sobol digital shift
  std::vector<std::size_t> grid_axes_;  // indices into dims_ of the values axes
  std::int64_t cells_ = 1;
  std::int64_t trials_ = 0;
  // calibration.covariance: its parameters of positive variance and the square root of their
  // correlation matrix (src/experiment/calibration_covariance.hpp); empty without one.
  std::vector<int> joint_parameters_;
  std::vector<double> joint_root_;
};

/// Fails with a ConfigError when an explicit initial pose (the paper's, or initial_pose.poses)
/// cannot start (start_problem), naming the pose and the feature. Random draws are not
/// refused: a trial whose draws find no start is not_started, counted apart (start_warnings).
void check_initial_poses(const Experiment& e, const TrialSampler& sampler);

/// Trials start_warnings draws (the first of the sweep) to see whether random starts can be
/// found.
inline constexpr std::int64_t kStartProbeTrials = 8;
/// A warning (for validate and run) when some of the first kStartProbeTrials random draws find
/// no start within initial_pose.max_redraws: those trials will be not_started. Empty otherwise.
std::vector<std::string> start_warnings(const Experiment& e, const TrialSampler& sampler);

}  // namespace vsrobust
