// Issue 6: baseline controllers run on the same trials, their comparison, adaptive stopping.
#include <catch2/catch.hpp>
#include <cstring>
#include <filesystem>

#include "test_util.hpp"
#include "tolerances.hpp"
#include "vsrobust/boundary.hpp"
#include "vsrobust/runner.hpp"
#include "vsrobust/summary.hpp"

using namespace vsrobust;
using namespace vsrobust::test;
using Catch::Contains;

TEST_CASE("axis-angle law of ref. 21: omega = -K_omega theta u, against its closed form", "[controllers]") {
  const Scene scene = paper_scene();
  SimulationOptions o;
  o.measurement = MeasurementMode::oracle;
  o.controller = ControllerKind::axis_angle;
  const LoopSetup L = make_loop_setup(scene, scene.A, Gains{4, 1, 1}, o);  // A_hat = A: R_hat = R
  for (double theta : {0.1, 1.0, 2.5, 3.1}) {
    const Vector3d u = points_in_desired(scene)[0].normalized();  // about the ray: the target stays in view
    RelativePose pose;
    pose.R = so3_exp(-theta * u);  // q = [cos(theta/2), u sin(theta/2)] per (21)
    LoopState s = initial_state(L, pose);
    REQUIRE(observe(L, s) == Status::converged);
    CHECK((s.omega - (-4.0 * theta * u)).norm() < 1e-9);
  }
  // The quaternion law at the same pose: omega = -K_omega sin(theta/2) u (38).
  SimulationOptions q = o;
  q.controller = ControllerKind::quaternion;
  const LoopSetup Lq = make_loop_setup(scene, scene.A, Gains{4, 1, 1}, q);
  RelativePose pose;
  pose.R = so3_exp(-2.0 * Vector3d::UnitZ());
  LoopState s = initial_state(Lq, pose);
  observe(Lq, s);
  CHECK((s.omega - (-4.0 * std::sin(1.0) * Vector3d::UnitZ())).norm() < 1e-12);
}

TEST_CASE("calibrated_quaternion measures with the true A: its estimate is the true quaternion", "[controllers]") {
  const Scene scene = paper_scene();
  SimulationOptions o;
  o.controller = ControllerKind::calibrated_quaternion;
  const LoopSetup L = make_loop_setup(scene, paper_A_hat(2), Gains{}, o);
  CHECK((L.A_tilde - Matrix3d::Identity()).norm() < kMachine);
  LoopState s = initial_state(L, relative_pose(paper_initial_camera(), scene.desired));
  REQUIRE(observe(L, s) == Status::converged);
  CHECK((s.q_hat - s.q).norm() < kImageVsOracle);
}

TEST_CASE("McNemar's exact test", "[controllers][summary]") {
  CHECK(mcnemar_exact_p(0, 0) == 1.0);
  CHECK(mcnemar_exact_p(5, 5) == Approx(1.0));
  CHECK(mcnemar_exact_p(0, 10) == Approx(2.0 / 1024).epsilon(1e-12));
  CHECK(mcnemar_exact_p(2, 8) == Approx(2 * (1.0 + 10 + 45) / 1024).epsilon(1e-12));
}

TEST_CASE("several controllers on the same trials: one row each, trial-major, compared pairwise", "[controllers][runner]") {
  const char* text = R"({"trials": 12, "seed": 5, "controllers": ["quaternion", "axis_angle", "calibrated_quaternion"],
    "calibration": {"alpha_scale": {"dist": "loguniform", "min": 0.5, "max": 2}},
    "initial_pose": {"rotation_angle_deg": {"dist": "uniform", "min": 150, "max": 179}, "translation_offset_m": 0.05},
    "scene": {"preset": "paper", "image_size": [400, 400]},
    "simulation": {"t_max": 6, "dt": 0.002, "tol_qv": 1e-4, "tol_e": 1e-4, "dwell_s": 0.2},
    "record": {"trajectories": 1, "every": 100}})";
  const Experiment e = load_experiment_text(text, "t");
  const std::string path = temp_path("controllers.h5");
  RunOptions o;
  o.output = path;
  o.progress = false;
  o.block = 5;
  const RunOutcome out = run_sweep(e, to_json(e).dump(), o);
  CHECK(out.trials == 12);
  const ResultsReader r(path);
  REQUIRE(r.rows() == 36);
  const auto trial = r.column("trial"), controller = r.column("controller");
  for (int j = 0; j < 36; ++j) {
    CHECK(trial[j] == j / 3);
    CHECK(controller[j] == j % 3);
  }
  // The quaternion rows equal a single-controller run of the same trials, bit for bit.
  Experiment single = e;
  single.controllers = {ControllerKind::quaternion};
  const TrialSampler sampler(single);
  const auto rows = r.read_rows(0, 36);
  for (int k = 0; k < 12; ++k) {
    const TrialRow alone = run_trial(single, sampler, k);
    for (std::size_t c = 0; c < trial_columns().size(); ++c) {
      const double a = column_value(alone, c), b = column_value(rows[3 * k], c);
      CHECK(std::memcmp(&a, &b, sizeof a) == 0);
    }
  }
  const TrialTable t = read_trial_table(r, "");
  const auto cmp = compare_controllers(t);
  REQUIRE(cmp.size() == 3);
  CHECK(cmp[0].trials == 12);
  const std::string md = render_markdown(t, SummaryOptions{});
  CHECK_THAT(md, Contains("# Controller: axis_angle") && Contains("McNemar"));
  CHECK(render_json(t, SummaryOptions{})["comparisons"].size() == 3);
  std::filesystem::remove(path);
}

TEST_CASE("adaptive stopping: a synthetic sweep of known rate stops at the first block where the 95% Wilson half-width < h", "[controllers][stop]") {
  Experiment e;
  e.stop_ci_half_width = 0.02;
  AdaptiveStop stop(e);
  const double p = 0.3;
  std::int64_t n = 0, k = 0, stopped_at = -1;
  for (int block = 0; block < 100 && stopped_at < 0; ++block) {
    std::vector<TrialRow> rows(100);
    for (auto& r : rows) {
      r.converged = (n * 3) % 10 < 3;  // exactly 3 in every 10: rate 0.3
      k += r.converged;
      ++n;
    }
    if (stop.add(rows)) stopped_at = n;
  }
  REQUIRE(stopped_at > 0);
  const Interval at = wilson_interval(k, stopped_at), before = wilson_interval(k - 30, stopped_at - 100);
  CHECK(0.5 * (at.hi - at.lo) < 0.02);
  CHECK(0.5 * (before.hi - before.lo) >= 0.02);
  // n ~ 1.96^2 p (1 - p) / h^2 = 2017: the first block boundary beyond it.
  CHECK(stopped_at == 2100);
  CHECK(at.lo < p);
  CHECK(at.hi > p);
}

TEST_CASE("a sweep with stop.ci_half_width ends early, complete, with fewer rows than the cap", "[controllers][stop]") {
  const Experiment e = load_experiment_text(R"({"trials": 2000, "seed": 2, "stop": {"ci_half_width": 0.05},
    "calibration": {"alpha_scale": {"dist": "loguniform", "min": 0.5, "max": 2}},
    "simulation": {"t_max": 3, "dt": 0.005, "tol_qv": 1e-2, "tol_e": 1e-2, "dwell_s": 0.05}})", "t");
  const std::string path = temp_path("stop.h5");
  RunOptions o;
  o.output = path;
  o.progress = false;
  o.block = 50;
  const RunOutcome out = run_sweep(e, to_json(e).dump(), o);
  CHECK(out.stopped_early);
  CHECK(out.trials < 2000);
  CHECK(out.trials % 50 == 0);
  const ResultsReader r(path);
  CHECK(r.complete());
  CHECK(r.rows() == out.trials);
  std::filesystem::remove(path);
  CHECK_THROWS_WITH(load_experiment_text(R"({"sampler": "lhs", "stop": {"ci_half_width": 0.01}})", "t"),
                    Contains("needs sampler \"random\" or \"sobol\""));
  CHECK_THROWS_WITH(load_experiment_text(R"({"stop": {"ci_half_width": 0}})", "t"), Contains("/stop/ci_half_width = 0: must be > 0"));
  CHECK_THROWS_WITH(load_experiment_text(R"({"controllers": ["quaternion", "axis_angel"]})", "t"),
                    Contains("/controllers/1") && Contains("did you mean \"axis_angle\"?"));
}

TEST_CASE("boundary search: bisection finds a known edge to the stated tolerance", "[boundary]") {
  for (double edge : {0.0, 0.3, 1.2345, 2.999}) {
    int evaluations = 0;
    bool censored = false;
    const double found = largest_true([&](double s) { return s <= edge; }, 3.0, 1e-3, evaluations, censored);
    CHECK(found <= edge);
    CHECK(edge - found <= 1e-3);
    CHECK_FALSE(censored);
    CHECK(evaluations <= 2 + 12);  // log2(3 / 1e-3) = 11.6 halvings
  }
  int ev = 0;
  bool censored = false;
  CHECK(largest_true([](double) { return true; }, 3.0, 1e-3, ev, censored) == 3.0);
  CHECK(censored);
}

TEST_CASE("boundary search: the guaranteed edge is where (47)-(49) stop holding, and the loop converges up to it", "[boundary]") {
  const Experiment e = load_experiment_text(R"({"trials": 6, "seed": 4, "sampler": "boundary",
    "boundary": {"max_error": 2.0, "tol": 0.01}, "gains": {"k_omega": 5, "k_v1": 20, "k_v2": 60},
    "bounds": {"z1_star_max": 3.6, "m1_star_norm_max": 1.1},
    "simulation": {"measurement": "oracle", "t_max": 20, "tol_qv": 1e-4, "tol_e": 1e-4, "dwell_s": 0.2}})", "t");
  const TrialSampler sampler(e);
  for (std::int64_t k = 0; k < 6; ++k) {
    const TrialRow row = run_trial(e, sampler, k);
    const TrialParams base = sampler.sample(k);
    INFO("direction " << k);
    REQUIRE(std::isfinite(row.edge_guaranteed));
    // (47)-(49) hold just below the guaranteed edge and not one tolerance above it.
    CHECK(condition_row(e, boundary_params(e, base, k, row.edge_guaranteed)).cond_49);
    if (row.edge_guaranteed + 0.01 < boundary_limit(e, k))
      CHECK_FALSE(condition_row(e, boundary_params(e, base, k, row.edge_guaranteed + 0.01)).cond_49);
    // Theorem 1: the loop converges wherever (47)-(49) hold, so the empirical edge is beyond.
    CHECK(row.edge_empirical >= row.edge_guaranteed_true - 0.01);
    CHECK(row.converged);  // the row describes the trial at its empirical edge
    CHECK(row.edge_runs >= 2);
    if (!row.edge_censored) CHECK(row.edge_runs > 2);  // censored: 2 runs (s = 0 and max_error)
  }
  CHECK_THROWS_WITH(load_experiment_text(R"({"boundary": {"tol": 0.1}})", "t"), Contains("needs \"sampler\": \"boundary\""));
  CHECK_THROWS_WITH(load_experiment_text(R"({"sampler": "boundary", "boundary": {"parameter": "alpha_scal"}})", "t"),
                    Contains("did you mean \"alpha_scale\"?"));
}
