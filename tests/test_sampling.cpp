// Samplers and distributions: LHS strata, Sobol against the reference sequence, grid product,
// counter-based reproducibility, initial poses.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <set>

#include "experiment/sampled_parameters.hpp"
#include "tolerances.hpp"
#include "vsrobust/sampling.hpp"
#include "vsrobust/trial.hpp"

using namespace vsrobust;
using namespace vsrobust::test;
using nlohmann::json;

namespace {
Experiment experiment(const std::string& text) { return load_experiment_text(text, "test.json"); }
}  // namespace

TEST_CASE("permute_index is a bijection of 0..n-1", "[sampling]") {
  for (std::uint64_t n : {1u, 2u, 7u, 64u, 97u, 1000u}) {
    std::set<std::uint64_t> seen;
    for (std::uint64_t k = 0; k < n; ++k) seen.insert(permute_index(k, n, 5, 3));
    CHECK(seen.size() == n);
    CHECK(*seen.rbegin() == n - 1);
  }
  CHECK(permute_index(3, 97, 5, 0) !=
        permute_index(3, 97, 5, 1));  // dimensions permuted independently
}

TEST_CASE("LHS: each stratum hit exactly once per dimension", "[sampling]") {
  const Experiment e = experiment(R"({"trials": 97, "sampler": "lhs", "calibration": {
      "alpha_scale": {"dist": "uniform", "min": 0.5, "max": 2}, "u0_offset_px": {"dist": "uniform", "min": -5, "max": 5}},
      "gains": {"k_v1": {"dist": "loguniform", "min": 1, "max": 10}}})");
  const TrialSampler s(e);
  REQUIRE(s.dimensions() == 3);
  for (std::size_t d = 0; d < 3; ++d) {
    std::set<int> strata;
    for (int k = 0; k < 97; ++k) {
      const double u = s.unit_point(k)[d];
      REQUIRE(u > 0);
      REQUIRE(u < 1);
      strata.insert(static_cast<int>(u * 97));
    }
    CHECK(strata.size() == 97);
  }
}

TEST_CASE("Sobol points (unscrambled) match the Joe-Kuo reference sequence", "[sampling]") {
  // Joe & Kuo's reference output (Gray-code order, the all-zero point skipped), d = 3.
  const double ref[][3] = {{0.5, 0.5, 0.5},       {0.75, 0.25, 0.25},      {0.25, 0.75, 0.75},
                           {0.375, 0.375, 0.625}, {0.875, 0.875, 0.125},   {0.625, 0.125, 0.875},
                           {0.125, 0.625, 0.375}, {0.1875, 0.3125, 0.9375}};
  for (int k = 0; k < 8; ++k) {
    const std::vector<double> p = sobol_point(static_cast<std::uint64_t>(k), 3, {});
    for (int j = 0; j < 3; ++j) CHECK(p[j] == Approx(ref[k][j]).margin(1e-12));
  }
}

TEST_CASE("scrambled Sobol stays a net: points 1..63 fall in distinct 1/64 cells per dimension",
          "[sampling]") {
  // With the all-zero point, the first 64 Sobol points hit each of 64 cells once per
  // dimension; a digital shift permutes cells, so the 63 points after it hit 63 distinct cells.
  const Experiment e = experiment(R"({"trials": 64, "sampler": "sobol", "calibration": {
      "alpha_scale": {"dist": "uniform", "min": 0.5, "max": 2}}, "gains": {"k_v1": {"dist": "uniform", "min": 1, "max": 2}}})");
  const TrialSampler s(e);
  for (std::size_t d = 0; d < 2; ++d) {
    std::set<int> cells;
    for (int k = 0; k < 63; ++k) cells.insert(static_cast<int>(s.unit_point(k)[d] * 64));
    CHECK(cells.size() == 63);
  }
  CHECK(s.unit_point(0)[0] != Approx(0.5));  // the digital shift moved it
}

TEST_CASE("grid covers the Cartesian product of the values axes exactly once", "[sampling]") {
  const Experiment e =
      experiment(R"({"sampler": "grid", "calibration": {"alpha_scale": {"values": [0.5, 1, 2]}},
      "gains": {"k_v1": {"values": [1, 10]}, "k_v2": {"values": [3, 30]}}})");
  const TrialSampler s(e);
  REQUIRE(s.trials() == 12);
  std::set<std::tuple<double, double, double>> cells;
  for (int k = 0; k < 12; ++k) {
    const TrialInputs p = s.sample(k);
    cells.insert({p.alpha_scale, p.gains.k_v1, p.gains.k_v2});
  }
  CHECK(cells.size() == 12);
}

TEST_CASE("a trial's parameters depend on (seed, k) alone, not on the order of sampling",
          "[sampling]") {
  for (const char* sampler : {"random", "lhs", "sobol"}) {
    const Experiment e =
        experiment(std::string(R"({"trials": 50, "seed": 9, "sampler": ")") + sampler + R"(",
        "calibration": {"alpha_scale": {"dist": "loguniform", "min": 0.1, "max": 10}},
        "initial_pose": {"rotation_angle_deg": {"dist": "uniform", "min": 0, "max": 40}, "translation_offset_m": 0.1}})");
    const TrialSampler a(e), b(e);
    const TrialInputs late = a.sample(37);
    for (int k = 0; k < 37; ++k) b.sample(k);
    const TrialInputs again = b.sample(37);
    CHECK(late.A_hat == again.A_hat);
    CHECK(late.pose.R == again.pose.R);
    CHECK(late.pose.x_f == again.pose.x_f);
    const Experiment other =
        experiment(std::string(R"({"trials": 50, "seed": 10, "sampler": ")") + sampler + R"(",
        "calibration": {"alpha_scale": {"dist": "loguniform", "min": 0.1, "max": 10}}})");
    CHECK(TrialSampler(other).sample(37).A_hat != late.A_hat);
  }
}

TEST_CASE("distributions map quantiles as specified", "[sampling]") {
  Distribution u;
  u.kind = Distribution::Kind::loguniform;
  u.min = 0.1;
  u.max = 10;
  CHECK(u.at(0.5) == Approx(1.0));
  CHECK(u.at(0.0) == Approx(0.1));
  Distribution n;
  n.kind = Distribution::Kind::normal;
  n.mean = 2;
  n.sd = 0.5;
  CHECK(n.at(0.5) == Approx(2.0));
  CHECK(n.at(0.8413447460685429) == Approx(2.5).epsilon(1e-9));
  n.truncated = true;
  n.min = 1.9;
  n.max = 3;
  for (double q : {1e-9, 0.3, 0.999999}) {
    CHECK(n.at(q) >= 1.9);
    CHECK(n.at(q) <= 3);
  }
  Distribution v;
  v.kind = Distribution::Kind::values;
  v.values = {1, 2, 3};
  CHECK(v.at(0.1) == 1);
  CHECK(v.at(0.5) == 2);
  CHECK(v.at(0.99) == 3);
}

TEST_CASE("random initial poses: the sampled angle, every feature visible, redraws counted",
          "[sampling]") {
  const Experiment e =
      experiment(R"({"trials": 40, "scene": {"preset": "paper", "image_size": [400, 400]},
      "initial_pose": {"rotation_angle_deg": {"dist": "uniform", "min": 0, "max": 179}, "translation_offset_m": 0.3}})");
  const TrialSampler s(e);
  int redrawn = 0;
  for (int k = 0; k < 40; ++k) {
    const TrialInputs p = s.sample(k);
    REQUIRE(p.pose_visible);
    CHECK(rad2deg(rotation_angle(p.pose.R)) == Approx(p.init_angle_deg).margin(1e-6));
    CHECK(p.pose.x_f.norm() == Approx(0.3));
    CHECK(all_features_visible(e.scene, p.pose, e.simulation.depth_min_m));
    redrawn += p.init_redraws > 0;
  }
  CHECK(redrawn > 0);
}

TEST_CASE("calibration by intrinsics and by A_tilde entries", "[sampling]") {
  const Experiment e =
      experiment(R"({"calibration": {"alpha_scale": 2, "beta_scale": "same", "u0_offset_px": 5}})");
  const TrialInputs p = TrialSampler(e).sample(0);
  CHECK(p.A_hat(0, 0) == Approx(2 * 122.5));
  CHECK(p.A_hat(0, 2) == Approx(105));
  CHECK(p.beta_scale == 2);
  const Experiment t =
      experiment(R"({"calibration": {"A_tilde": {"a11": 1.5, "a12": 0.1, "a22": 0.8}}})");
  const Matrix3d At = calibration_error(TrialSampler(t).sample(0).A_hat, t.scene.A);
  CHECK(At(0, 0) == Approx(1.5));
  CHECK(At(0, 1) == Approx(0.1));
  CHECK(At(1, 1) == Approx(0.8));
}

TEST_CASE("init_translation_m is the initial offset ||x_f|| of the relative pose, for both presets",
          "[sampling]") {
  const Experiment paper = experiment(R"({"initial_pose": {"preset": "paper"}})");
  const TrialInputs p = TrialSampler(paper).sample(0);
  // x_f = x_f1 - R x_f2 (SPEC §2): 1.733 m for the paper's poses, not ||x_f1 - x_f2|| = 1.2247 m.
  CHECK(p.init_translation_m == Approx(p.pose.x_f.norm()).epsilon(kMachine));
  CHECK(p.init_translation_m == Approx(1.733).margin(kPrintedGain));  // to three decimals
  const Experiment random =
      experiment(R"({"initial_pose": {"rotation_angle_deg": 30, "translation_offset_m": 0.2}})");
  const TrialInputs r = TrialSampler(random).sample(3);
  CHECK(r.init_translation_m == 0.2);
  CHECK(r.pose.x_f.norm() == Approx(r.init_translation_m).epsilon(kMachine));
}

namespace {
// The study of issue 29: a 640 x 480 camera, the square target 0.5 m ahead, four vanishing
// points; `pose` is the initial_pose object, `fov` simulation.fov.
Experiment new_user_study(const std::string& pose, const std::string& fov, int trials = 40) {
  return experiment(R"({"seed": 3, "trials": )" + std::to_string(trials) + R"(, "sampler": "lhs",
    "scene": {"A": [[600, 0, 320], [0, 600, 240], [0, 0, 1]],
      "points": [[0.075, 0.075, 0], [0.075, -0.075, 0], [-0.075, -0.075, 0], [-0.075, 0.075, 0]],
      "vanishing": [[0.25, 0.15, 1], [0.22, -0.2, 1], [-0.27, -0.12, 1], [-0.2, 0.18, 1]],
      "desired_pose": {"rotation_sequence_deg": [], "translation_m": [0, 0, 0.5]},
      "image_size": [640, 480]},
    "initial_pose": )" +
                    pose + R"(, "simulation": {"fov": ")" + fov + R"("}})");
}
const char* kOrbitSweep =
    R"({"preset": "random", "model": "orbit", "polar_deg": {"dist": "uniform", "min": 0, "max": 10},
        "roll_deg": {"dist": "uniform", "min": -60, "max": 60}})";
}  // namespace

TEST_CASE(
    "start_problem names the first feature that keeps a loop from starting: behind the camera "
    "(delta_1 of Section 6), or outside the image under fov = fail",
    "[sampling][not_started]") {
  const Experiment e = new_user_study(kOrbitSweep, "fail");
  CHECK_FALSE(start_problem(e.scene, RelativePose{}, e.simulation.depth_min_m, {}, true));
  RelativePose aside;
  aside.x_f = Vector3d(0.3, 0, 0);  // the target 0.3 m to the side at 0.5 m: out of view
  CHECK(start_problem(e.scene, aside, e.simulation.depth_min_m, {}, true) ==
        std::string("target point 0 at pixel (770, 330), outside the 640 x 480 image"));
  CHECK_FALSE(start_problem(e.scene, aside, e.simulation.depth_min_m, {}, false));
  RelativePose behind;
  behind.x_f = Vector3d(0, 0, -1.0);  // the target 0.5 m behind the camera
  CHECK(start_problem(e.scene, behind, e.simulation.depth_min_m, {}, false) ==
        std::string("target point 0 at depth -0.5 m, not beyond simulation.depth_min_m = 0.001 m"));
}

TEST_CASE(
    "fov = fail: an orbit start that cannot be seen is not redrawn (no tilt) and does not start - "
    "fov = ignore: the same starts are posed",
    "[sampling][not_started]") {
  const Experiment fail = new_user_study(kOrbitSweep, "fail");
  const Experiment ignore = new_user_study(kOrbitSweep, "ignore");
  const TrialSampler sf(fail), si(ignore);
  int hidden = 0;
  for (int k = 0; k < 40; ++k) {
    const TrialInputs f = sf.sample(k), i = si.sample(k);
    CHECK(f.init_redraws == 0);
    CHECK(f.pose_visible == all_features_visible(fail.scene, f.pose, fail.simulation.depth_min_m));
    CHECK(i.pose_visible);
    CHECK((i.pose.R - f.pose.R).norm() == 0);  // the same draw, whether it can start or not
    hidden += !f.pose_visible;
  }
  CHECK(hidden > 0);
}

TEST_CASE(
    "fov = ignore: a random start need not be visible, so rotations beyond the field of view are "
    "posed once max_redraws are spent - fov = fail: they do not start",
    "[sampling][not_started]") {
  // A tilt of 40 deg about the camera's x axis: the image is 2 x 22 deg high.
  const char* tilted = R"({"preset": "random", "rotation_angle_deg": 40, "axis": [1, 0, 0],
      "translation_offset_m": 0, "max_redraws": 10})";
  const Experiment ignore = new_user_study(tilted, "ignore"), fail = new_user_study(tilted, "fail");
  const TrialSampler si(ignore), sf(fail);
  for (int k = 0; k < 20; ++k) {
    const TrialInputs i = si.sample(k), f = sf.sample(k);
    CHECK(i.pose_visible);
    CHECK(i.init_redraws == 10);  // no visible draw
    CHECK(rad2deg(rotation_angle(i.pose.R)) == Approx(40).margin(kRotation));
    CHECK_FALSE(all_features_visible(fail.scene, i.pose, fail.simulation.depth_min_m));
    CHECK(std::isfinite(i.init_axis.x()));
    CHECK_FALSE(f.pose_visible);
    CHECK((f.pose.R - i.pose.R).norm() == 0);  // the same last draw
  }
  // Issue 29 item 1: a random start that cannot be found is counted (not_started), not refused;
  // validate and run warn of it.
  CHECK_NOTHROW(check_initial_poses(fail, sf));
  CHECK(start_warnings(fail, sf) ==
        std::vector<std::string>{
            "/initial_pose: 8 of the first 8 trials have no pose with every feature visible "
            "within initial_pose.max_redraws (trial 0: rotation 40 deg, offset 0 m, 11 draw(s)); "
            "such trials are not started (status not_started): counted apart, in no rate; reduce "
            "the angle or offset, or enlarge the image"});
  CHECK(start_warnings(ignore, si).empty());
  // A visible draw is the same pose under either policy.
  const char* small = R"({"preset": "random", "rotation_angle_deg": 5, "translation_offset_m": 0})";
  const TrialInputs a = TrialSampler(new_user_study(small, "ignore")).sample(3),
                    b = TrialSampler(new_user_study(small, "fail")).sample(3);
  CHECK((a.pose.R - b.pose.R).norm() == 0);
  CHECK(a.init_redraws == b.init_redraws);
}

TEST_CASE(
    "an explicit initial pose that cannot start is refused before any work, naming the pose and "
    "the feature",
    "[sampling][not_started]") {
  const char* poses = R"({"model": "explicit", "poses": [
      {"rotation_sequence_deg": [], "translation_m": [0, 0, 0.5]},
      {"rotation_sequence_deg": [], "translation_m": [0.3, 0, 0.5]}]})";
  const Experiment fail = new_user_study(poses, "fail", 2);
  CHECK_FALSE(TrialSampler(fail).sample(1).pose_visible);
  CHECK_THROWS_WITH(check_initial_poses(fail, TrialSampler(fail)),
                    "/initial_pose/poses/1 (rotation 0 deg, offset 0.3 m): target point 0 at pixel "
                    "(770, 330), outside the 640 x 480 image; with simulation.fov = \"fail\" a "
                    "trial must start with every feature in the image (move the pose, or set "
                    "simulation.fov = \"ignore\")");
  const Experiment ignore = new_user_study(poses, "ignore", 2);
  CHECK_NOTHROW(check_initial_poses(ignore, TrialSampler(ignore)));
  CHECK(TrialSampler(ignore).sample(1).pose_visible);
}

// The sampled parameters' declaration (src/experiment/sampled_parameters.hpp, the table in
// trial.cpp).
namespace {
// Two experiments between them drawing every parameter: intrinsics with an own beta_scale and
// about_centre poses; A_tilde entries (10) and orbit poses.
const char* const kParameterContexts[] = {
    R"({"calibration": {"beta_scale": 1}, "initial_pose": {"model": "about_centre"}})",
    R"({"calibration": {"A_tilde": {}}, "initial_pose": {"model": "orbit"}})",
    // calibration.from, as stored (the file as read): its true camera's entries.
    R"({"scene": {"preset": "lab"}, "calibration": {"from": {"path": "c.yaml", "format": "ros",
        "camera_matrix": [[812, 0, 321], [0, 815, 243], [0, 0, 1]],
        "distortion": {"k1": 0, "k2": 0, "p1": 0, "p2": 0}, "image_size": [640, 480]}}})"};

// The context in which the experiment draws q.
json context_of(const SampledParameter& q) {
  for (const char* text : kParameterContexts)
    if (q.applies(experiment(text))) return json::parse(text);
  FAIL("no context draws " << q.name);
  return {};
}

std::vector<std::string> names_of(const std::vector<Dimension>& dims) {
  std::vector<std::string> names;
  for (const Dimension& d : dims) names.push_back(d.name);
  return names;
}

bool same_value(double a, double b) { return std::isnan(a) ? std::isnan(b) : a == b; }

// A parameter that no experiment file has: what a test adds to the table.
Distribution g_extra = InitialPoseSpec::uniform(-2, 3);
double g_extra_value = kNaN;
SampledParameter extra_parameter(int slot) {
  return {"test_extra",
          slot,
          "",
          [](const Experiment&) -> const Distribution& { return g_extra; },
          [](const Experiment&) { return true; },
          SampledParameter::Stage::inputs,
          [](TrialInputs&, double v) { g_extra_value = v; },
          [](const TrialInputs&) { return g_extra_value; },
          [](const Experiment&, double v) { return v == 0; }};  // a real-loop effect's rule
}
}  // namespace

TEST_CASE("every sampled parameter is a column of /trials and a key of the experiment file",
          "[sampling]") {
  const std::vector<SampledParameter>& table = sampled_parameters();
  CHECK(check_parameter_table(table).empty());
  const std::vector<std::string> keys = accepted_keys();
  for (const SampledParameter& q : table) {
    INFO(q.name);
    CHECK(column_index(q.name) >= 0);
    CHECK(std::find(keys.begin(), keys.end(), q.key) != keys.end());
  }
}

TEST_CASE("a sampled parameter's key makes it a dimension, in slot order", "[sampling]") {
  for (const SampledParameter& q : sampled_parameters()) {
    INFO(q.name << " (" << q.key << ")");
    json j = context_of(q);
    // (an infinite default, scene.vanishing_distance_m's, has no JSON number: 1 m instead)
    const double d = q.distribution(load_experiment(j)).value, v = std::isfinite(d) ? d : 1.0;
    j[json::json_pointer(q.key)] = {{"values", {v, v}}};  // sampled, at a legal value
    const std::vector<std::string> names = names_of(sampled_dimensions(load_experiment(j)));
    CHECK(std::find(names.begin(), names.end(), q.name) != names.end());
    int last = -1;
    for (const std::string& n : names) {
      const auto it = std::find_if(sampled_parameters().begin(), sampled_parameters().end(),
                                   [&](const SampledParameter& p) { return n == p.name; });
      REQUIRE(it != sampled_parameters().end());
      CHECK(it->slot > last);
      last = it->slot;
    }
  }
}

TEST_CASE("a sampled parameter's draw lands in its column of the row (10)", "[sampling]") {
  for (const char* text : kParameterContexts) {
    Experiment e = experiment(text);
    // Every parameter the context draws at a value of its own (a whole number: latency too).
    for (const SampledParameter& q : sampled_parameters())
      if (q.applies(e)) {
        auto& d = const_cast<Distribution&>(q.distribution(e));  // e's own
        d.kind = Distribution::Kind::values;
        d.values = {static_cast<double>(q.slot + 2)};
      }
    const TrialInputs in = TrialSampler(e).sample(0);
    const TrialRow row = condition_row(e, in);
    for (const SampledParameter& q : sampled_parameters()) {
      if (!q.applies(e)) continue;
      INFO(text << ": " << q.name);
      const double x = q.slot + 2;
      CHECK(q.load(in) == x);
      // at11 ... at23 are A_tilde of A_hat = A A_tilde^-1 (10): equal up to rounding.
      CHECK(column_value(row, static_cast<std::size_t>(column_index(q.name))) ==
            Approx(x).epsilon(kMachine));
    }
  }
}

TEST_CASE("a parameter added at the next slot moves no other draw", "[sampling]") {
  std::vector<SampledParameter> table = sampled_parameters();
  table.push_back(extra_parameter(static_cast<int>(table.size())));
  REQUIRE(check_parameter_table(table).empty());
  const Experiment e = experiment(R"({"trials": 16, "sampler": "lhs",
      "calibration": {"alpha_scale": {"dist": "loguniform", "min": 0.5, "max": 2},
                      "phi_offset_deg": {"dist": "uniform", "min": -2, "max": 2}},
      "gains": {"k_v1": {"dist": "uniform", "min": 1, "max": 4}},
      "simulation": {"pixel_noise_px": {"dist": "uniform", "min": 0, "max": 0.5}},
      "scene": {"distortion": {"p1": {"dist": "uniform", "min": -0.001, "max": 0.001}}},
      "initial_pose": {"rotation_angle_deg": {"dist": "uniform", "min": 0, "max": 30}}})");
  std::vector<std::string> names = names_of(sampled_dimensions(e));
  names.push_back("test_extra");
  CHECK(names_of(sampled_dimensions(e, table)) == names);
  const TrialSampler sampler(e);
  for (std::int64_t k = 0; k < 16; ++k) {
    const std::vector<double> u = sampler.unit_point(k);
    std::vector<double> u_extra = u;
    u_extra.push_back((static_cast<double>(k) + 0.5) / 16);
    TrialInputs before, after;
    for (const auto stage : {SampledParameter::Stage::inputs, SampledParameter::Stage::pose}) {
      draw_parameters(sampled_parameters(), e, u, stage, before);
      draw_parameters(table, e, u_extra, stage, after);
    }
    for (const SampledParameter& q : sampled_parameters()) {
      INFO("trial " << k << ": " << q.name);
      CHECK(same_value(q.load(before), q.load(after)));
    }
    CHECK(g_extra_value == g_extra.at(u_extra.back()));
  }
  // Its Theorem 1 rule joins the others': a trial of the default experiment is in scope by
  // every parameter's rule, and out of it by the new one's when its value is not zero.
  const Experiment plain;
  const TrialInputs in = TrialSampler(plain).sample(0);
  CHECK(parameters_in_scope(plain, in, sampled_parameters()));
  g_extra_value = 0;
  CHECK(parameters_in_scope(plain, in, table));
  g_extra_value = 0.5;
  CHECK_FALSE(parameters_in_scope(plain, in, table));
}

TEST_CASE("a sampled-parameter table with a slot out of place or a name twice is refused",
          "[sampling]") {
  const std::vector<SampledParameter>& table = sampled_parameters();
  const std::string n = std::to_string(table.size());
  std::vector<SampledParameter> gap = table;
  gap.push_back(extra_parameter(static_cast<int>(table.size()) + 1));
  CHECK(check_parameter_table(gap) ==
        "sampled parameter test_extra has slot " + std::to_string(table.size() + 1) +
            " where slot " + n + " is due (slots are unique and dense from 0, the table in slot " +
            "order)");
  std::vector<SampledParameter> taken = table;
  taken.push_back(extra_parameter(0));
  CHECK(check_parameter_table(taken) ==
        "sampled parameter test_extra has slot 0 where slot " + n +
            " is due (slots are unique and dense from 0, the table in slot order)");
  std::vector<SampledParameter> twice = table;
  twice.push_back(table.front());
  twice.back().slot = static_cast<int>(table.size());
  CHECK(check_parameter_table(twice) ==
        std::string("sampled parameter ") + table.front().name + " declared twice");
}

TEST_CASE(
    "the paper's initial pose is checked with the trial's lens and landmarks (issue 32): a lens "
    "that takes a feature out of the image is refused under fov = fail",
    "[sampling][not_started]") {
  const std::string lens = R"({"scene": {"distortion": {"k1": 10}}, "simulation": {"fov": )";
  const Experiment fail = experiment(lens + R"("fail"}})");
  CHECK_THROWS_WITH(check_initial_poses(fail, TrialSampler(fail)),
                    "/initial_pose = \"paper\": a feature is outside the image at the initial pose "
                    "(fov = \"fail\"): vanishing point 1 at pixel (180.3, 215.1), outside the 200 "
                    "x 200 image");
  const Experiment ignore = experiment(lens + R"("ignore"}})");
  CHECK_NOTHROW(check_initial_poses(ignore, TrialSampler(ignore)));
  // without the lens the paper's start sees every feature
  const Experiment pinhole = experiment(R"({"simulation": {"fov": "fail"}})");
  CHECK_NOTHROW(check_initial_poses(pinhole, TrialSampler(pinhole)));
}
