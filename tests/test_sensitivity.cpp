// Issue 7: Saltelli's scheme and the Sobol indices, against the Ishigami function.
#include <catch2/catch.hpp>
#include <cmath>

#include "tolerances.hpp"
#include "vsrobust/geometry.hpp"
#include "vsrobust/sampling.hpp"
#include "vsrobust/sensitivity.hpp"

using namespace vsrobust;

namespace {
double ishigami(double x1, double x2, double x3) {
  constexpr double a = 7, b = 0.1;
  return std::sin(x1) + a * std::sin(x2) * std::sin(x2) + b * std::pow(x3, 4) * std::sin(x1);
}
}  // namespace

TEST_CASE("Saltelli layout: A, B and AB_i share coordinates as the scheme says", "[sensitivity]") {
  const std::size_t d = 3;
  for (std::uint64_t g = 0; g < 5; ++g) {
    const auto A = saltelli_point(g * (d + 2), d, {}), B = saltelli_point(g * (d + 2) + 1, d, {});
    for (std::size_t i = 0; i < d; ++i) {
      const auto ABi = saltelli_point(g * (d + 2) + 2 + i, d, {});
      for (std::size_t j = 0; j < d; ++j) CHECK(ABi[j] == (j == i ? B[j] : A[j]));
    }
  }
}

TEST_CASE("Sobol indices of the Ishigami function match the analytic values", "[sensitivity]") {
  // Analytic (a = 7, b = 0.1): S = 0.3139, 0.4424, 0; ST = 0.5576, 0.4424, 0.2437.
  const std::size_t d = 3;
  const std::uint64_t groups = 1 << 14;
  std::vector<std::uint64_t> shift = {0x9E3779B97F4A7C15ull, 0xBF58476D1CE4E5B9ull,
                                      0x94D049BB133111EBull, 0x2545F4914F6CDD1Dull,
                                      0x5851F42D4C957F2Dull, 0x14057B7EF767814Full};
  std::vector<double> f;
  for (std::uint64_t k = 0; k < groups * (d + 2); ++k) {
    const auto u = saltelli_point(k, d, shift);
    f.push_back(ishigami(-kPi + 2 * kPi * u[0], -kPi + 2 * kPi * u[1], -kPi + 2 * kPi * u[2]));
  }
  const auto s = sobol_indices(f, d, {"x1", "x2", "x3"}, 200, 7);
  const double first[] = {0.3139, 0.4424, 0.0}, total[] = {0.5576, 0.4424, 0.2437};
  constexpr double kEstimatorError = 0.02;  // 2^14 Sobol groups
  for (std::size_t i = 0; i < d; ++i) {
    INFO(s[i].name);
    CHECK(s[i].first == Approx(first[i]).margin(kEstimatorError));
    CHECK(s[i].total == Approx(total[i]).margin(kEstimatorError));
    CHECK(s[i].first_lo <= s[i].first);
    CHECK(s[i].first_hi >= s[i].first);
    CHECK(s[i].total_lo < total[i] + kEstimatorError);
    CHECK(s[i].total_hi > total[i] - kEstimatorError);
  }
}

TEST_CASE("a saltelli experiment runs trials x (d + 2) closed loops", "[sensitivity]") {
  const Experiment e = load_experiment_text(R"({"trials": 8, "sampler": "saltelli",
    "calibration": {"alpha_scale": {"dist": "loguniform", "min": 0.5, "max": 2}},
    "gains": {"k_v1": {"dist": "uniform", "min": 1, "max": 10}}})",
                                            "t");
  const TrialSampler s(e);
  CHECK(s.dimensions() == 2);
  CHECK(s.trials() == 32);
  // Trial 2 (AB_1) has alpha_scale from B (trial 1) and k_v1 from A (trial 0).
  CHECK(s.sample(2).alpha_scale == s.sample(1).alpha_scale);
  CHECK(s.sample(2).gains.k_v1 == s.sample(0).gains.k_v1);
  CHECK_THROWS_WITH(TrialSampler(load_experiment_text(R"({"sampler": "saltelli"})", "t")),
                    Catch::Contains("needs at least one sampled parameter"));
}

// Issue 29 item 2: the noise floor, what the controller measures at the goal under the
// experiment's pixel noise (probe_frame at R = I, x_f = 0), and the tolerances within 2x of it.
namespace {
// The issue's new-user scene: a 640 x 480 camera, a 0.15 m square at 0.5 m, calibration errors.
nlohmann::json floor_experiment(double noise_px) {
  return nlohmann::json::parse(R"({"seed": 3, "trials": 400, "sampler": "lhs",
    "scene": {"A": [[600, 0, 320], [0, 600, 240], [0, 0, 1]],
      "points": [[0.075, 0.075, 0], [0.075, -0.075, 0], [-0.075, -0.075, 0], [-0.075, 0.075, 0]],
      "vanishing": [[0.25, 0.15, 1], [0.22, -0.2, 1], [-0.27, -0.12, 1], [-0.2, 0.18, 1]],
      "desired_pose": {"rotation_sequence_deg": [], "translation_m": [0, 0, 0.5]},
      "image_size": [640, 480]},
    "initial_pose": {"preset": "random", "rotation_angle_deg": {"dist": "uniform", "min": 0,
      "max": 30}},
    "calibration": {"alpha_scale": {"dist": "uniform", "min": 0.7, "max": 1.3},
      "u0_offset_px": {"dist": "uniform", "min": -25, "max": 25}},
    "simulation": {"t_max": 20, "tol_angle_deg": 0.5, "tol_pixel_px": 1, "pixel_noise_px": )" +
                               std::to_string(noise_px) + "}}");
}
Experiment floor_experiment_with(double noise_px, const std::string& key, double value) {
  nlohmann::json j = floor_experiment(noise_px);
  j["simulation"].erase(key == "tol_qv" ? "tol_angle_deg" : key == "tol_e" ? "tol_pixel_px" : "");
  j["simulation"][key] = value;
  return load_experiment(j);
}
// The p95 of the largest of N independent 2-D Gaussian errors of sigma 1 (each norm Rayleigh):
// P(max < x) = (1 - exp(-x^2 / 2))^N = 0.95.
double rayleigh_max_p95(int N) { return std::sqrt(-2.0 * std::log(1.0 - std::pow(0.95, 1.0 / N))); }
}  // namespace

TEST_CASE(
    "noise floor: zero without pixel noise or rounding, and no warning however small the "
    "ball",
    "[sensitivity][noise-floor]") {
  const Experiment e = floor_experiment_with(0.0, "tol_pixel_px", 1e-9);
  const NoiseFloor f = noise_floor(e);
  CHECK_FALSE(f.noisy);
  CHECK(f.frames == 0);
  CHECK(f.pixel_px == 0);
  CHECK(f.angle_deg == 0);
  CHECK(f.qv_hat == 0);
  CHECK(f.e_hat == 0);
  CHECK(floor_warnings(e, f).empty());
  CHECK(noise_floor_warnings(e).empty());
}

TEST_CASE(
    "noise floor: the pixel floor is the p95 of the largest of N Rayleigh errors, linear "
    "in sigma, and the (29), (42) floors grow with it",
    "[sensitivity][noise-floor]") {
  const NoiseFloor a = noise_floor(load_experiment(floor_experiment(0.3)));
  const NoiseFloor b = noise_floor(load_experiment(floor_experiment(0.6)));
  REQUIRE(a.noisy);
  CHECK(a.trials == kNoiseFloorTrials);
  CHECK(a.frames == kNoiseFloorTrials * kNoiseFloorFrames);
  CHECK(a.rejected == 0);
  // The measured pixel minus the desired one is the noise itself (no lens, no rounding).
  CHECK(a.pixel_px == Approx(0.3 * rayleigh_max_p95(4)).epsilon(test::kNoiseFloorP95));
  // The same normals scaled: the pixel floor doubles exactly, the estimates to first order.
  CHECK(b.pixel_px == Approx(2 * a.pixel_px).epsilon(test::kMachine));
  CHECK(b.angle_deg == Approx(2 * a.angle_deg).epsilon(test::kNoiseFloorLinear));
  CHECK(b.e_hat == Approx(2 * a.e_hat).epsilon(test::kNoiseFloorLinear));
  CHECK(a.angle_deg == Approx(rad2deg(2 * std::asin(a.qv_hat))).epsilon(test::kEstimate));
  CHECK(a.e_hat > 0);
}

TEST_CASE(
    "noise floor: a tolerance within 2x of its floor is warned of, naming the floor and a "
    "value that is not within 2x",
    "[sensitivity][noise-floor]") {
  const Experiment e = load_experiment(floor_experiment(0.3));
  const NoiseFloor f = noise_floor(e);
  // The 1 px ball at 0.3 px noise (issue 29): within 2x of the ~0.89 px floor.
  const std::vector<FloorWarning> w = floor_warnings(e, f);
  REQUIRE_FALSE(w.empty());
  const FloorWarning& px = w.back();
  CHECK(px.key == "simulation.tol_pixel_px");
  CHECK(px.value == 1.0);
  CHECK(px.floor == f.pixel_px);
  CHECK(px.not_within >= kNoiseFloorMargin * f.pixel_px);
  CHECK(px.not_within <= kNoiseFloorMargin * f.pixel_px * (1 + test::kRoundUp2));
  CHECK(px.text == "simulation.tol_pixel_px = 1 px is within 2x of its noise floor " +
                       format_number(f.pixel_px) +
                       " px (the p95 at the goal of the largest pixel error the camera measures, "
                       "over 16 trials x 128 frames of the experiment's pixel noise): trials that "
                       "sit in the ball may be counted as timeouts; tol_pixel_px = " +
                       format_number(px.not_within) + " px is not within 2x of it");
  std::vector<std::string> texts;
  for (const FloorWarning& x : w) texts.push_back(x.text);
  CHECK(noise_floor_warnings(e) == texts);
  // The 0.5 deg rotation ball is well above its floor: not warned of.
  CHECK(kNoiseFloorMargin * f.angle_deg < 0.5);
  CHECK(w.size() == 1);
  // The suggested value is not warned of, nor is a 2 px ball.
  for (double tol : {px.not_within, 2.0})
    for (const FloorWarning& x : floor_warnings(floor_experiment_with(0.3, "tol_pixel_px", tol), f))
      CHECK(x.key != "simulation.tol_pixel_px");
  // Every tolerance in use has its floor: tol_qv and tol_e of the asymptotic test too.
  const Experiment qv = floor_experiment_with(0.3, "tol_qv", 1e-6);
  const Experiment eh = floor_experiment_with(0.3, "tol_e", 1e-6);
  CHECK(floor_warnings(qv, noise_floor(qv)).front().key == "simulation.tol_qv");
  CHECK(floor_warnings(qv, noise_floor(qv)).front().floor == f.qv_hat);
  CHECK(floor_warnings(eh, noise_floor(eh)).back().key == "simulation.tol_e");
  CHECK(floor_warnings(eh, noise_floor(eh)).back().floor == f.e_hat);
}

TEST_CASE("noise floor in the summary: the warnings and the failed trials' median frac_inside",
          "[sensitivity][noise-floor][summary]") {
  const Experiment e = load_experiment(floor_experiment(0.3));
  TrialTable t;
  const auto converged = static_cast<double>(Status::converged),
             timeout = static_cast<double>(Status::timeout), fov = static_cast<double>(Status::fov);
  t.columns["status"] = {converged, timeout, timeout, timeout, fov};
  t.columns["frac_inside"] = {1.0, 0.99, 0.98, 0.5, std::nan("")};  // fov: no steady window
  CHECK(noise_floor_table(t, SummaryOptions{}).empty());            // no config: no floor
  t.config = to_json(e).dump();
  const Table tab = noise_floor_table(t, SummaryOptions{});
  const std::vector<FloorWarning> w = floor_warnings(e, noise_floor(e));
  REQUIRE(tab.rows.size() == w.size());
  CHECK(tab.at(w.size() - 1, "tolerance").s == "simulation.tol_pixel_px");
  CHECK(tab.at(w.size() - 1, "floor").x == w.back().floor);
  REQUIRE(tab.notes.size() == w.size());
  CHECK(tab.notes.back().text ==
        "Noise floor: " + w.back().text +
            ". Here 3 trials ran to t_max without converging; they spent a median 0.98 of the "
            "steady window inside the ball.");
  CHECK(tab.notes.back().loud);
  // Noise-free rows: no table.
  t.config = to_json(floor_experiment_with(0.0, "tol_pixel_px", 1.0)).dump();
  CHECK(noise_floor_table(t, SummaryOptions{}).empty());
}
