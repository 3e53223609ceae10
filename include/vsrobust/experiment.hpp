#pragma once
// The experiment file of docs/experiment.md as plain typed structs with every default (in-class
// initialisers), its loader, validation before any work, and `--set key.path=value`.
//
// Every key is declared once, with its unit, rule and description
// (src/experiment/experiment_fields.hpp, in the manner of Drake's Serialize(Archive*)); that one
// declaration drives parsing (with unknown-key errors), to_json (what `validate` prints and results
// store), the list of keys, and experiments/schema.json itself (`vsrobust schema`). Rules that
// relate several keys are checked in one pass, validate(), after parsing (the Ceres
// ...OptionsAreValid pattern).
//
// Errors name the JSON path, the value and the rule, e.g.
//   /gains/k_omega = -1: must be > 0
// and unknown keys or enum strings name the nearest valid one.
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "vsrobust/calibration_file.hpp"
#include "vsrobust/conditions.hpp"
#include "vsrobust/error.hpp"
#include "vsrobust/names.hpp"
#include "vsrobust/scene.hpp"
#include "vsrobust/simulator.hpp"

namespace vsrobust {

/// A sampled quantity D (docs/experiment.md): a number, {"dist": "uniform"|"loguniform", "min",
/// "max"}, {"dist": "normal", "mean", "sd", optional "min"/"max"}, or {"values": [...]}.
struct Distribution {
  enum class Kind { fixed, uniform, loguniform, normal, values };
  Kind kind = Kind::fixed;
  double value = 0;            // fixed
  double min = 0, max = 0;     // uniform, loguniform, normal truncation
  double mean = 0, sd = 1;     // normal
  bool truncated = false;      // normal with min/max
  std::vector<double> values;  // values
  static Distribution fixed(double v) {
    Distribution d;
    d.value = v;
    return d;
  }
  bool sampled() const { return kind != Kind::fixed; }
  /// The value at quantile u in (0, 1) (for values: element floor(u n)).
  double at(double u) const;
};

#define VSROBUST_SAMPLERS(X) X(random) X(lhs) X(sobol) X(grid) X(boundary) X(saltelli) X(points)
VSROBUST_ENUM(SamplerKind, VSROBUST_SAMPLERS)
#define VSROBUST_SCENE_PRESETS(X) X(paper) X(lab) X(custom)
VSROBUST_ENUM(ScenePreset, VSROBUST_SCENE_PRESETS)
#define VSROBUST_POSE_PRESETS(X) X(paper) X(random)
VSROBUST_ENUM(PosePreset, VSROBUST_POSE_PRESETS)
/// How random initial poses are drawn: about_centre rotates the desired camera about its own
/// centre (and shifts it); orbit places the camera on a spherical cap around the target
/// centre, looking at it; explicit takes the listed poses in turn.
#define VSROBUST_POSE_MODELS(X) \
  X(about_centre, "about_centre") X(orbit, "orbit") X(explicit_, "explicit")
VSROBUST_ENUM_NAMED(PoseModel, VSROBUST_POSE_MODELS)
#define VSROBUST_CALIBRATION_MODES(X) X(intrinsics) X(A_hat) X(A_tilde) X(from)
VSROBUST_ENUM(CalibrationMode, VSROBUST_CALIBRATION_MODES)

/// A lens as distributions (include/vsrobust/lens.hpp: Brown–Conrady, OpenCV's convention):
/// the true camera's ("scene.distortion") or the controller's estimate
/// ("calibration.distortion", with which it undistorts every measured pixel). Each
/// coefficient a distribution, 0 by default (no lens; no correction).
struct DistortionSpec {
  Distribution k1 = Distribution::fixed(0);  // 1 (per unit r^2 in normalised coordinates)
  Distribution k2 = Distribution::fixed(0);  // 1 (per unit r^4)
  Distribution p1 = Distribution::fixed(0);  // 1 (tangential)
  Distribution p2 = Distribution::fixed(0);  // 1 (tangential)
  static bool nonzero(const Distribution& d) { return d.sampled() || d.value != 0; }
  bool active() const { return nonzero(k1) || nonzero(k2) || nonzero(p1) || nonzero(p2); }
};

struct CalibrationSpec {
  CalibrationMode mode = CalibrationMode::intrinsics;
  // intrinsics: A_hat = (7) of (alpha * alpha_scale, beta * beta_scale, phi + phi_offset,
  // u0 + u0_offset, v0 + v0_offset) with the true A's parameters.
  Distribution alpha_scale = Distribution::fixed(1);  // 1
  Distribution beta_scale = Distribution::fixed(1);   // 1
  bool beta_same = true;                              // beta_scale = "same": beta scales with alpha
  Distribution phi_offset_deg = Distribution::fixed(0);  // deg
  Distribution u0_offset_px = Distribution::fixed(0);    // px
  Distribution v0_offset_px = Distribution::fixed(0);    // px
  Matrix3d A_hat = paper_scene().A;                      // mode A_hat, px
  // mode A_tilde: the five entries of (10), dimensionless.
  Distribution a11 = Distribution::fixed(1), a12 = Distribution::fixed(0),
               a13 = Distribution::fixed(0), a22 = Distribution::fixed(1),
               a23 = Distribution::fixed(0);
  DistortionSpec distortion;  // the lens estimate ("calibration.distortion"); none: uncorrected
  // mode from ("calibration.from", docs/calibration.md): the file's camera is A_hat and its lens
  // the estimate; the true camera is drawn around it, entry by entry, from `camera` (whose
  // default, and scene.distortion's, is a Gaussian of the file's value with sd = std_scale
  // times calibration.std, else the file's own standard deviations, else 0).
  CameraCalibration file;
  std::array<double, 9> std = {kNaN, kNaN, kNaN, kNaN, kNaN,
                               kNaN, kNaN, kNaN, kNaN};  // kCalibrationParameters; NaN: not given
  double std_scale = 1;                                  // every standard deviation times this
  // calibration.covariance (instead of std): the covariance of the named parameters about the
  // file's values, drawn jointly (docs/calibration.md, "Correlated uncertainties").
  struct Covariance {
    std::vector<int> parameters;  // indices into kCalibrationParameters, distinct
    std::vector<double> matrix;   // n x n, row-major (px^2, px, 1 as the pair's units); as given
    bool given() const { return !parameters.empty(); }
  } covariance;
  struct TrueCamera {  // px; fixed NaN: not given (the default above)
    Distribution fx = Distribution::fixed(kNaN), fy = Distribution::fixed(kNaN),
                 cx = Distribution::fixed(kNaN), cy = Distribution::fixed(kNaN),
                 skew = Distribution::fixed(kNaN);
  } camera;
};

struct GainSpec {
  Distribution k_omega = Distribution::fixed(5);  // rad/s
  Distribution k_v1 = Distribution::fixed(2);     // m/s
  Distribution k_v2 = Distribution::fixed(3);     // m/s
};

struct InitialPoseSpec {
  PosePreset preset = PosePreset::paper;  // "paper": R1, x_f1 of §8
  PoseModel model = PoseModel::about_centre;
  // about_centre
  Distribution rotation_angle_deg = Distribution::fixed(0);  // deg, in [0, 180]
  Vector3d axis = Vector3d::Zero();  // the rotation axis in F*; zero: uniformly random
  Distribution translation_offset_m = Distribution::fixed(0);  // m, in a random direction
  // orbit: the camera at distance_m from the target centre (0: the desired distance), at
  // polar_deg from the desired viewing direction and azimuth_deg about it, looking at the
  // centre, rolled by roll_deg about its optical axis and tilted off it by tilt_deg.
  Distribution distance_m = Distribution::fixed(0);
  Distribution polar_deg = Distribution::fixed(0);
  Distribution azimuth_deg = uniform(0, 360);
  Distribution roll_deg = Distribution::fixed(0);
  Distribution tilt_deg = Distribution::fixed(0);
  // explicit: camera poses F <- I (x = R1 O + x_f1), trial k takes pose k mod n
  std::vector<Pose> poses;
  int max_redraws = 10000;  // bounded rejection until every feature is visible
  static Distribution uniform(double lo, double hi) {
    Distribution d;
    d.kind = Distribution::Kind::uniform;
    d.min = lo;
    d.max = hi;
    return d;
  }
};

/// Real-loop effects that can be sampled like any other quantity (LoopEffects holds one
/// trial's values).
struct LoopEffectsSpec {
  Distribution pixel_noise_px =
      Distribution::fixed(0);  // px, Gaussian sigma on every pixel coordinate
  Distribution frame_rate_hz = Distribution::fixed(0);   // Hz; 0: a frame every control period
  Distribution latency_frames = Distribution::fixed(0);  // frames (integers, <= 15)
  Distribution v_max = Distribution::fixed(0);           // m/s; 0: no saturation
  Distribution omega_max = Distribution::fixed(0);       // rad/s; 0: no saturation
  // Gross pixel errors ("simulation.outliers"): per frame and pixel, with probability rate, a
  // displacement of magnitude_px in a uniform direction; rate 0: none.
  struct Outliers {
    Distribution rate = Distribution::fixed(0);           // 1, in [0, 1]
    Distribution magnitude_px = Distribution::fixed(20);  // px, >= 0
  } outliers;
};

/// The camera-to-effector calibration error (experiment key "extrinsic").
struct ExtrinsicSpec {
  Distribution rotation_deg = Distribution::fixed(0);  // deg, about a random axis
  Distribution lever_arm_m = Distribution::fixed(0);   // m, in a random direction
};

struct RecordSpec {
  int trajectories = 0;  // trajectories of the first N trials
  int every = 10;        // one row every N control periods
};

/// "stop": {"ci_half_width": h}: end a random or Sobol sweep at the first block boundary where
/// the 95% Wilson half-width of the (first controller's) rate is below h; trials stays the cap.
struct StopSpec {
  double ci_half_width = 0;  // 0: run every trial
};

/// "sampler": "boundary": per trial, a direction in calibration-error space, and bisection for
/// the largest error at which the loop still converges and the largest at which (47)-(49)
/// still hold.
struct BoundarySpec {
  // "" : random unit directions D in the space of (a11, a12, a13, a22, a23), A_tilde = I + s D.
  // "alpha_scale": alpha_hat = alpha e^{+-s} (beta scales with it), the sign alternating with k.
  // "at11" ... "at23": A_tilde = I + s (+-e_entry), the sign alternating with k.
  std::string parameter;
  double max_error = 3.0;  // s searched in [0, max_error]
  double tol = 0.01;       // bisection stops when the bracket is below tol
};

/// "sampler": "points": trial k is the point unit[k mod n] of (0, 1)^d (the sampled
/// dimensions in sampled_dimensions order, mapped by each distribution's quantile), its other
/// random draws (the initial pose's axis and direction, the extrinsic directions, the pixel
/// noise) those of trial stream_trial. What `vsrobust worst` writes: each evaluated point a trial.
struct PointsSpec {
  std::vector<std::vector<double>> unit;
  std::int64_t stream_trial = 0;
};

struct Experiment {
  std::string name = "unnamed";
  std::string description;  // free text, kept with the results
  std::uint64_t seed = 1;
  std::int64_t trials = 1000;
  bool trials_given = false;  // for grid: trials defaults to the number of cells
  SamplerKind sampler = SamplerKind::random;
  // "controller": one law, or "controllers": several run on the same sampled trials (one row
  // per trial and controller, trial-major).
  std::vector<ControllerKind> controllers = {ControllerKind::quaternion};
  StopSpec stop;
  BoundarySpec boundary;
  PointsSpec points;
  ScenePreset scene_preset = ScenePreset::paper;
  Scene scene = paper_scene();
  DistortionSpec distortion;  // the true camera's lens ("scene.distortion")
  // m, the vanishing features' distance from the desired camera ("scene.vanishing_distance_m");
  // infinity: exact directions
  Distribution vanishing_distance_m = Distribution::fixed(std::numeric_limits<double>::infinity());
  CalibrationSpec calibration;
  GainSpec gains;
  InitialPoseSpec initial_pose;
  Bounds bounds;
  SimulationOptions simulation;
  LoopEffectsSpec effects;  // keys of "simulation" that are distributions
  ExtrinsicSpec extrinsic;
  Robot robot;  // the robot's velocity loop (experiment key "robot"; fixed for the sweep)
  RecordSpec record;
};

constexpr std::int64_t kMaxTrials = 1'000'000'000;  // a sane limit on one sweep

/// Parse (every key's own rule) and validate (the rules that relate keys). Throws ConfigError.
Experiment load_experiment(const nlohmann::json& j);
Experiment load_experiment_text(const std::string& text, const std::string& source);
/// load_experiment of a file, its calibration.from read relative to the file's directory.
Experiment load_experiment_file(const std::string& path);
/// A string /calibration/from (a path relative to base_dir; "" the working directory) replaced
/// by the calibration file it names, as read (an object that loads without the file); a
/// ConfigError names the file, its field, the value and the rule (docs/calibration.md).
void resolve_calibration_from(nlohmann::json& j, const std::string& base_dir);
/// The rules that relate several keys, in one pass (load_experiment calls it).
void validate(const Experiment& e);

/// What is legal but likely not meant, as sentences (validate and run print them): bounds that
/// do not bound the scene, so that cond_49 and cond_49_sum can never hold.
std::vector<std::string> experiment_warnings(const Experiment& e);

/// Limits on every JSON text read (an experiment file or string, a --set value, a results
/// file's stored config): a text longer, a nesting deeper or a string (key or value) longer is
/// refused as ConfigError naming the JSON path and the limit, before anything else is done
/// with it (docs/experiment-files.md).
constexpr std::size_t kMaxJsonText = std::size_t{64} << 20;   // bytes
constexpr std::size_t kMaxJsonDepth = 64;                     // nested objects and arrays
constexpr std::size_t kMaxJsonString = std::size_t{1} << 16;  // bytes of one key or string

/// The raw JSON of a file: syntax errors and duplicate keys as ConfigError (with line and
/// column, or the JSON path of the duplicate); the limits above as ConfigError.
nlohmann::json parse_json_text(const std::string& text, const std::string& source);
nlohmann::json read_json_file(const std::string& path);

/// An override `a.b.c=value` on a JSON document: value parsed as JSON, else taken as a string.
void apply_override(nlohmann::json& j, const std::string& assignment);

/// The experiment with every default filled in (what `validate` prints and results store).
nlohmann::json to_json(const Experiment& e);

/// Every key path the loader accepts (e.g. "/simulation/dt").
std::vector<std::string> accepted_keys();

/// The JSON Schema (2020-12) of the experiment file, generated from the declarations; its
/// defaults are what load_experiment fills in. experiments/schema.json is this, printed.
nlohmann::json experiment_schema();

/// The sampled quantities of an experiment in sampler order, with their column names: the
/// dimensions of the lhs / sobol / grid / saltelli designs.
struct Dimension {
  const Distribution* distribution;
  std::string name;
};
std::vector<Dimension> sampled_dimensions(const Experiment& e);

/// The lab scene's default initial poses: random about_centre, rotation uniform in [0, 40] deg
/// about a uniformly random axis, offset uniform in [0, 0.15] m.
InitialPoseSpec lab_initial_pose();

/// The presets as experiments: "paper-1", "paper-2", "paper-3" (§8), "lab" (the lab scene's
/// real loop: docs/real-loop.md).
nlohmann::json preset_json(const std::string& preset);

/// The built-in default sweep: the paper's scene and gains under calibration error.
nlohmann::json default_sweep_json();

}  // namespace vsrobust
