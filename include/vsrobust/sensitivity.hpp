#pragma once
// Sensitivity of the outcome to the sampled inputs, and of the measurement to the pixel noise.
//
// Global sensitivity: first-order and total Sobol indices from Saltelli's scheme, with
// bootstrap 95% intervals. Estimators: S_i = mean(f_B (f_ABi - f_A)) / V (Saltelli et al.
// 2010), ST_i = mean((f_A - f_ABi)^2) / (2 V) (Jansen 1999), V the variance of f_A and f_B.
//
// The noise floor (docs/real-loop.md, "The noise floor"): what the controller measures at the
// goal under the experiment's pixel noise and rounding, without a closed loop, and the
// convergence tolerances that lie within 2x of it.
#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "vsrobust/experiment.hpp"
#include "vsrobust/simulator.hpp"
#include "vsrobust/summary.hpp"

namespace vsrobust {

struct SobolIndex {
  std::string name;
  double first = 0, first_lo = 0, first_hi = 0;  // S_i and its bootstrap 95% interval
  double total = 0, total_lo = 0, total_hi = 0;  // ST_i
};

/// f in Saltelli order: f[g (d + 2) + j], j = 0 (A), 1 (B), 2 + i (AB_i); groups g = 0..N-1.
std::vector<SobolIndex> sobol_indices(const std::vector<double>& f, std::size_t d,
                                      const std::vector<std::string>& names, int bootstrap = 500,
                                      std::uint64_t seed = 1);

/// A saltelli sweep's indices for one output column ("converged", "t_conv" or
/// "decay_rate"; t_conv of a trial that never converged is censored at its t_end, a
/// non-finite decay_rate counts 0), over its first controller's rows, whole Saltelli groups.
struct SensitivityStudy {
  std::vector<SobolIndex> indices;
  std::int64_t groups = 0;  // base points used
};
SensitivityStudy sensitivity_of(const std::string& results_path, const std::string& output,
                                int bootstrap);

std::string sensitivity_markdown(const std::vector<SobolIndex>& s, const std::string& output,
                                 std::int64_t groups);
nlohmann::json sensitivity_json(const std::vector<SobolIndex>& s, const std::string& output,
                                std::int64_t groups);

// ------------------------------------------------------------------ the noise floor

/// One camera frame of a loop at `pose`, measured as observe() measures it: the true pixels
/// (6) through the true A and the true lens (L.effects.lens), corrupt_pixels (the loop's
/// noise sigma and rounding, keyed by L.noise and step k), the controller's undistortion with
/// its lens estimate, measure_image with A_hat and check_frame with the loop's options.
struct ProbedFrame {
  Measurement m;
  std::optional<Rejection> rejected;  // why check_frame rejects it (nothing: accepted)
  double qv_hat = 0;                  // ||q_hat_v|| (29)
  double angle_hat_deg = 0;           // the angle the controller reads, 2 asin ||q_hat_v||, deg
  double e_hat = 0;                   // ||e_hat|| (42)
  // max_i ||p_i - p_i*|| of the measured target pixels against the desired image as the
  // controller holds it (A_hat m_hat_i*), px
  double pixel_px = 0;
};
ProbedFrame probe_frame(const LoopSetup& L, const RelativePose& pose, std::uint64_t k);

/// The frames the floor is measured on: kNoiseFloorFrames frames at the goal for each of the
/// first kNoiseFloorTrials trials (their sampled A_hat, noise sigma and lenses, their noise
/// streams), pooled.
constexpr std::int64_t kNoiseFloorTrials = 16;
constexpr std::int64_t kNoiseFloorFrames = 128;
/// A tolerance below this multiple of its floor is warned of.
constexpr double kNoiseFloorMargin = 2.0;

/// The p95 over those frames of what the controller measures at the goal, where its true
/// error is zero. Without pixel noise and rounding (or in oracle mode) every floor is 0 and no
/// frame is drawn.
struct NoiseFloor {
  bool noisy = false;  // the experiment has pixel noise or rounding in image mode
  std::int64_t trials = 0, frames = 0;
  double qv_hat = 0;          // ||q_hat_v||
  double e_hat = 0;           // ||e_hat||
  double angle_deg = 0;       // 2 asin ||q_hat_v||, deg
  double pixel_px = 0;        // max_i ||p_i - p_i*||, px
  std::int64_t rejected = 0;  // frames check_frame rejected (counted in the p95 all the same)
};
NoiseFloor noise_floor(const Experiment& e);

/// A convergence tolerance in use (tol_angle_deg or tol_qv, tol_pixel_px or tol_e) below
/// kNoiseFloorMargin times its floor: the ball is as small as what the camera can tell apart,
/// and trials that sit in it are reported as timeouts.
struct FloorWarning {
  std::string key;        // "simulation.tol_pixel_px"
  std::string unit;       // "px", "deg" or "" (dimensionless)
  double value = 0;       // the tolerance
  double floor = 0;       // its floor
  double not_within = 0;  // a value that is not within kNoiseFloorMargin of it: 2 floor, rounded up
  std::string text;       // the warning as a sentence
};
std::vector<FloorWarning> floor_warnings(const Experiment& e, const NoiseFloor& f);
/// floor_warnings(e, noise_floor(e)) as sentences: what `run` and `validate` print.
std::vector<std::string> noise_floor_warnings(const Experiment& e);

/// The summary's "noise_floor" table: the warnings of the experiment the rows were run with
/// (TrialTable::config) and the median frac_inside of its failed trials; empty without any.
Table noise_floor_table(const TrialTable& t, const SummaryOptions& o);

}  // namespace vsrobust
