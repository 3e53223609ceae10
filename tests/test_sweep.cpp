// The sweep: determinism across thread counts and blocks, several controllers on the same
// trials, adaptive stopping, refusals, and the smoke sweep.
#include <catch2/catch.hpp>
#include <chrono>
#include <cstring>
#include <thread>

#include "test_util.hpp"
#include "tolerances.hpp"
#include "vsrobust/expect.hpp"
#include "vsrobust/sampling.hpp"
#include "vsrobust/summary.hpp"
#include "vsrobust/sweep.hpp"

using namespace vsrobust;
using namespace vsrobust::test;
using Catch::Contains;

namespace {
const char* kSweep = R"({"name": "determinism", "seed": 11, "trials": 60, "sampler": "random",
  "calibration": {"alpha_scale": {"dist": "loguniform", "min": 0.3, "max": 3}, "u0_offset_px": {"dist": "uniform", "min": -20, "max": 20}},
  "gains": {"k_v1": {"dist": "loguniform", "min": 1, "max": 20}},
  "initial_pose": {"rotation_angle_deg": {"dist": "uniform", "min": 0, "max": 60}, "translation_offset_m": 0.2},
  "scene": {"preset": "paper", "image_size": [400, 400]},
  "simulation": {"t_max": 4, "dt": 0.002, "pixel_noise_px": 0.001, "tol_qv": 1e-2, "tol_e": 1e-2, "steady_window_s": 1},
  "record": {"trajectories": 2, "every": 50}})";

RunOptions options(const std::string& path, std::int64_t block = 1024, int threads = 0) {
  RunOptions o;
  o.output = path;
  o.block = block;
  o.threads = threads;
  return o;
}

std::vector<TrialRow> run(const Experiment& e, int threads, std::int64_t block) {
  const TempFile path("t" + std::to_string(threads) + "_" + std::to_string(block) + ".h5");
  run_sweep(e, options(path, block, threads));
  const ResultsReader r(path);
  return r.read_rows(0, r.rows());
}

void check_identical(const std::vector<TrialRow>& a, const std::vector<TrialRow>& b) {
  REQUIRE(a.size() == b.size());
  for (std::size_t i = 0; i < a.size(); ++i)
    for (std::size_t c = 0; c < trial_columns().size(); ++c) {
      INFO("row " << i << " column " << trial_columns()[c].name);
      CHECK(same_bits(column_value(a[i], c), column_value(b[i], c)));
    }
}
}  // namespace

TEST_CASE("rows are bitwise identical for 1, 2 and 3 threads and any block size",
          "[sweep][determinism]") {
  const Experiment e = load_experiment_text(kSweep, "test.json");
  const auto one = run(e, 1, 256);
  check_identical(one, run(e, 2, 256));
  check_identical(one, run(e, 3, 7));
  int converged = 0;
  for (const auto& r : one) converged += r.run.converged;
  CHECK(converged > 0);  // the sweep is not trivially failing
}

TEST_CASE(
    "path metrics are identical for 1 and 2 threads: 180 deg about the optical axis, every law",
    "[sweep][determinism][path]") {
  const char* text = R"({"trials": 4, "seed": 15, "sampler": "random", "scene": {"preset": "lab"},
    "controllers": ["quaternion", "axis_angle", "axis_angle_thetau", "calibrated_quaternion"],
    "calibration": {"alpha_scale": {"dist": "uniform", "min": 0.9, "max": 1.1}},
    "initial_pose": {"model": "about_centre", "axis": [0, 0, 1], "rotation_angle_deg": {"values": [150, 180]},
                     "translation_offset_m": 0},
    "simulation": {"t_max": 3, "dt": 0.002, "pixel_noise_px": 0.1, "tol_qv": 1e-2, "tol_e": 1e-2, "steady_window_s": 1}})";
  const Experiment e = load_experiment_text(text, "t");
  const auto one = run(e, 1, 3);
  check_identical(one, run(e, 2, 3));
  double moved = 0;
  for (const auto& r : one) moved += r.run.path.rotation_travelled_deg;
  CHECK(moved > 0);  // the metrics were measured, not left at their defaults
}

TEST_CASE(
    "the summary shows, per controller and initial pose, convergence, retreat and feature "
    "excursion of the 180 deg roll",
    "[sweep][summary][path]") {
  const char* text = R"({"trials": 2, "seed": 15, "sampler": "grid", "scene": {"preset": "lab"},
    "controllers": ["quaternion", "axis_angle"],
    "bounds": {"z1_star_max": 0.7, "m1_star_norm_max": 1.05},
    "initial_pose": {"model": "about_centre", "axis": [0, 0, 1], "rotation_angle_deg": {"values": [30, 180]},
                     "translation_offset_m": 0},
    "simulation": {"t_max": 20, "tol_qv": 1e-5, "tol_e": 1e-5, "dwell_s": 0.5}})";
  const Experiment e = load_experiment_text(text, "t");
  const TempFile path("roll180.h5");
  run_sweep(e, options(path));
  const ResultsReader r(path);
  const TableDocument d = summarize(read_trial_table(r, SummaryOptions{}), SummaryOptions{});
  const nlohmann::json j = to_json(d)["tables"]["paths_by_controller"];
  REQUIRE(j["rows"].size() == 4);  // 2 controllers x 2 poses
  const std::string md = to_markdown(d);
  CHECK_THAT(md, Contains("# Path metrics by controller and initial pose") &&
                     Contains("| quaternion | 180 deg about (0, 0, 1), 0 m | 1 | 100.00% |"));
  CHECK_THAT(md, Contains("### Path metrics by outcome"));
  for (const auto& row : j["rows"]) {
    INFO(row.dump());
    CHECK(row["retreat_m_max"].get<double>() < kMachine);  // docs/path-metrics.md, finding 1
  }
}

TEST_CASE("a trial run on its own reproduces its row in the sweep", "[sweep][determinism]") {
  const Experiment e = load_experiment_text(kSweep, "test.json");
  const auto rows = run(e, 2, 16);
  const TrialSampler s(e);
  for (std::int64_t k : {0, 17, 59})
    check_identical({run_trial(e, s, k)}, {rows[static_cast<std::size_t>(k)]});
}

TEST_CASE("run refuses an existing file without force and creates nothing for a bad pose set",
          "[sweep][errors]") {
  const TempFile path("exists.h5");
  Experiment small = load_experiment_text(kSweep, "test.json");
  small.trials = 3;
  run_sweep(small, options(path));
  CHECK_THROWS_AS(run_sweep(small, options(path)), FileExistsError);
  std::filesystem::remove(path.path());
  // An explicit pose that cannot start is refused before any file is made.
  const Experiment never = load_experiment_text(
      R"({"trials": 2, "initial_pose": {"model": "explicit", "poses": [
          {"rotation_sequence_deg": [], "translation_m": [5, 0, 3.5]}]}})",
      "t");
  CHECK_THROWS_WITH(run_sweep(never, options(path)),
                    Contains("/initial_pose/poses/0") && Contains("behind the camera"));
  CHECK_FALSE(std::filesystem::exists(path.path()));
  // Random draws that find no start are not refused (issue 29 item 1): those trials are
  // not_started, counted apart from every rate.
  const Experiment unstartable = load_experiment_text(
      R"({"trials": 5, "initial_pose": {"rotation_angle_deg": 170, "translation_offset_m": 80, "max_redraws": 50}})",
      "t");
  CHECK_FALSE(start_warnings(unstartable, TrialSampler(unstartable)).empty());
  CHECK_NOTHROW(run_sweep(unstartable, options(path)));
  const TrialTable ran = started_rows(
      read_trial_table(ResultsReader(path.path()), std::vector<std::string>{"status"}));
  CHECK(ran.not_started > 0);
  CHECK(ran.not_started + static_cast<std::int64_t>(ran.rows()) == 5);
}

TEST_CASE("several controllers on the same trials: one row each, trial-major, compared pairwise",
          "[sweep][controller]") {
  const char* text =
      R"({"trials": 12, "seed": 5, "controllers": ["quaternion", "axis_angle", "calibrated_quaternion"],
    "calibration": {"alpha_scale": {"dist": "loguniform", "min": 0.5, "max": 2}},
    "initial_pose": {"rotation_angle_deg": {"dist": "uniform", "min": 150, "max": 179}, "translation_offset_m": 0.05},
    "scene": {"preset": "paper", "image_size": [400, 400]},
    "simulation": {"t_max": 6, "dt": 0.002, "tol_qv": 1e-4, "tol_e": 1e-4, "dwell_s": 0.2},
    "record": {"trajectories": 1, "every": 100}})";
  const Experiment e = load_experiment_text(text, "t");
  const TempFile path("controllers.h5");
  const RunOutcome out = run_sweep(e, options(path, 5));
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
  for (int k = 0; k < 12; ++k) check_identical({run_trial(single, sampler, k)}, {rows[3 * k]});
  const TrialTable t = read_trial_table(r, SummaryOptions{});
  const auto cmp = compare_controllers(t);
  REQUIRE(cmp.size() == 3);
  CHECK(cmp[0].trials == 12);
  const TableDocument d = summarize(t, SummaryOptions{});
  CHECK_THAT(to_markdown(d), Contains("# Controller: axis_angle") && Contains("McNemar"));
  CHECK(to_json(d)["tables"]["comparisons"]["rows"].size() == 3);
}

TEST_CASE(
    "adaptive stopping: a synthetic sweep of known rate stops at the first block where the 95% "
    "Wilson half-width < h",
    "[sweep][stop]") {
  Experiment e;
  e.stop.ci_half_width = 0.02;
  AdaptiveStop stop(e);
  const double p = 0.3;
  std::int64_t n = 0, k = 0, stopped_at = -1;
  for (int block = 0; block < 100 && stopped_at < 0; ++block) {
    std::vector<TrialRow> rows(100);
    for (auto& r : rows) {
      r.run.converged = (n * 3) % 10 < 3;  // exactly 3 in every 10: rate 0.3
      k += r.run.converged;
      ++n;
    }
    if (stop.add(rows)) stopped_at = n;
  }
  REQUIRE(stopped_at > 0);
  const Interval at = wilson_interval(k, stopped_at),
                 before = wilson_interval(k - 30, stopped_at - 100);
  CHECK(0.5 * (at.hi - at.lo) < 0.02);
  CHECK(0.5 * (before.hi - before.lo) >= 0.02);
  // n ~ 1.96^2 p (1 - p) / h^2 = 2017: the first block boundary beyond it.
  CHECK(stopped_at == 2100);
  CHECK(at.lo < p);
  CHECK(at.hi > p);
}

TEST_CASE("a sweep with stop.ci_half_width ends early, complete, with fewer rows than the cap",
          "[sweep][stop]") {
  const Experiment e =
      load_experiment_text(R"({"trials": 2000, "seed": 2, "stop": {"ci_half_width": 0.05},
    "calibration": {"alpha_scale": {"dist": "loguniform", "min": 0.5, "max": 2}},
    "simulation": {"t_max": 3, "dt": 0.005, "tol_qv": 1e-2, "tol_e": 1e-2, "dwell_s": 0.05}})",
                           "t");
  const TempFile path("stop.h5");
  const RunOutcome out = run_sweep(e, options(path, 50));
  CHECK(out.stopped_early);
  CHECK(out.trials < 2000);
  CHECK(out.trials % 50 == 0);
  const ResultsReader r(path);
  CHECK(r.complete());
  CHECK(r.rows() == out.trials);
}

TEST_CASE("a stop request ends the sweep at a block boundary, consistent and resumable",
          "[sweep][stop]") {
  const Experiment e = load_experiment_text(kSweep, "test.json");
  const TempFile path("interrupted.h5");
  std::atomic<bool> stop{false};
  RunOptions o = options(path, 10, 1);
  o.stop = &stop;
  std::int64_t reports = 0;
  o.progress = [&](std::int64_t done, std::int64_t) {
    ++reports;
    if (done >= 20) stop = true;  // asked after the second block
  };
  const RunOutcome out = run_sweep(e, o);
  CHECK(out.interrupted);
  CHECK(out.trials == 20);
  CHECK(reports == 3);  // the start, then two blocks
  CHECK_FALSE(ResultsReader(path).complete());
  o.stop = nullptr;
  o.resume = true;
  const RunOutcome rest = run_sweep(e, o);
  CHECK_FALSE(rest.interrupted);
  CHECK(rest.trials == 60);
  const ResultsReader r(path);
  check_identical(r.read_rows(0, r.rows()), run(e, 2, 1024));
}

TEST_CASE("a stop after the trials in flight keeps the trials run before them, whole and exact",
          "[sweep][stop]") {
  Experiment e = load_experiment_text(kSweep, "test.json");
  e.trials = 200;
  const TrialSampler sampler(e);
  const auto nc = static_cast<std::int64_t>(e.controllers.size());
  std::vector<TrialRow> all, rows;
  std::vector<Trajectory> all_tr, tr;
  REQUIRE(compute_block(e, sampler, 0, 200, all, all_tr) == 200);
  // Requested before the block: nothing is run.
  std::atomic<bool> stop{true};
  CHECK(compute_block(e, sampler, 0, 200, rows, tr, &stop) == 0);
  CHECK(rows.empty());
  CHECK(tr.empty());
  // Requested while the threads run (at whatever trial they are): a prefix of whole trials,
  // each row and trajectory that of the uninterrupted block.
  for (const int delay_ms : {0, 2, 10}) {
    stop = false;
    std::thread stopper([&] {
      std::this_thread::sleep_for(std::chrono::milliseconds(delay_ms));
      stop = true;
    });
    const std::int64_t k = compute_block(e, sampler, 0, 200, rows, tr, &stop);
    stopper.join();
    INFO("stopped after " << k << " trials (" << delay_ms << " ms)");
    REQUIRE(static_cast<std::int64_t>(rows.size()) == k * nc);
    REQUIRE(tr.size() == std::min<std::size_t>(all_tr.size(), static_cast<std::size_t>(k * nc)));
    check_identical(rows, std::vector<TrialRow>(all.begin(), all.begin() + k * nc));
    for (std::size_t j = 0; j < tr.size(); ++j) CHECK(tr[j].t == all_tr[j].t);
  }
}

TEST_CASE("the smoke sweep runs and its summary is sane", "[sweep][smoke]") {
  const Experiment e =
      load_experiment_file(std::string(VSROBUST_SOURCE_DIR) + "/experiments/smoke.json");
  const TempFile path("smoke.h5");
  const RunOutcome out = run_sweep(e, options(path));
  CHECK(out.trials == e.trials);
  const ResultsReader r(path);
  CHECK(r.complete());
  const SummaryOptions o{"alpha_scale", 5, false};
  const TrialTable t = read_trial_table(r, o);
  const RateCount c = rate_count(t);
  CHECK(c.n == e.trials);
  CHECK(c.rate() > 0.9);                                // this region converges (issue 2's sweep)
  CHECK(theorem1_flags(t).contradiction_count() == 0);  // no trial contradicts Theorem 1
  CHECK(condition_counts(t, "cond_49")[0][0] > 0);      // some trials satisfy (47)-(49)
  CHECK(bins_of(t, o).bins.size() == 5);
}

TEST_CASE("a sweep's options are checked before any work, the Python module's included",
          "[sweep][errors]") {
  const TempFile path("options.h5");
  const Experiment e = load_experiment(nlohmann::json{{"trials", 2}});
  // block = 0 divided by zero (SIGFPE) in the Python module before (issue 28).
  CHECK_THROWS_WITH(run_sweep(e, options(path, 0)),
                    "block = 0: must be >= 1 and <= " + std::to_string(kMaxBlock));
  CHECK_THROWS_WITH(run_sweep(e, options(path, 1024, 1000000)),
                    "threads = 1000000: must be >= 0 and <= " + std::to_string(kMaxThreads));
  CHECK_FALSE(std::filesystem::exists(path.path()));
}

TEST_CASE(
    "bounds before work: the memory and disk of a sweep from the experiment, refused "
    "above a limit with the figure, a warning above half",
    "[sweep][errors]") {
  // Issue 28's experiment: one trajectory of 10^9 rows (it aborted under a 3 GB limit).
  const Experiment big = load_experiment(nlohmann::json::parse(
      R"({"trials": 1, "simulation": {"dt": 1e-6, "t_max": 1000, "stop_on_convergence": false},
          "record": {"trajectories": 1, "every": 1}})"));
  const SweepFootprint f = sweep_footprint(big, 1024);
  CHECK(f.trajectory_rows == 1000000003);  // t_max / dt + 1 steps, every one, and the final
  CHECK(f.trajectories == 1);
  CHECK(f.held == 1);
  const double points = static_cast<double>(desired_pixels(big.scene).size());
  // t, q, q_hat, e, v, omega, V and the pixels twice (pixels, pixels_measured), each a vector
  const double row = 8.0 * 19 + 2 * 16 * points;
  const double pixel_rows = 2.0 * sizeof(std::vector<Eigen::Vector2d>);
  CHECK(f.memory == 1000000003.0 * (row + pixel_rows));
  CHECK(f.disk == 8.0 * static_cast<double>(trial_columns().size()) + 1000000003.0 * row);
  const TempFile path("big.h5");
  RunOptions o = options(path);
  o.max_memory = 3'000'000'000;
  CHECK_THROWS_WITH(run_sweep(big, o),
                    "/record: the sweep's trajectories take about " + byte_text(f.memory) +
                        " of memory (1 recorded trajectory of 1000000003 rows held at once), "
                        "more than the 3.0 GB allowed (max_memory)");
  CHECK_FALSE(std::filesystem::exists(path.path()));
  CHECK_FALSE(std::filesystem::exists(path.path() + ".tmp"));
  // The memory held is one block's trajectories; the disk is every trajectory and row.
  Experiment many = big;
  many.trials = 5000;
  many.record.trajectories = 3000;
  many.simulation.t_max = 1;
  many.simulation.dt = 0.001;
  const SweepFootprint m = sweep_footprint(many, 1024);
  CHECK(m.held == 1024);
  CHECK(m.trajectories == 3000);
  CHECK(m.memory == 1024.0 * 1003 * (row + pixel_rows));
  CHECK(sweep_footprint(many, 512).memory == m.memory / 2);
  o.max_memory = static_cast<std::int64_t>(1.5 * m.memory);
  o.max_disk = static_cast<std::int64_t>(1.5 * m.disk);
  const std::vector<std::string> w = check_footprint(many, o);
  REQUIRE(w.size() == 2);
  CHECK_THAT(w[0], Contains("more than half of the " + byte_text(1.5 * m.memory) + " allowed"));
  CHECK_THAT(w[1], Contains("(the rows, and 3000 recorded trajectories of 1003 rows)"));
  o.max_disk = static_cast<std::int64_t>(0.9 * m.disk);
  CHECK_THROWS_WITH(check_footprint(many, o), Contains("of disk") && Contains("(max_disk)"));
}

TEST_CASE(
    "summarize_and_gate: summarize's tables, the gate's verdict last - an unknown column refused",
    "[sweep][summary]") {
  Experiment e = load_experiment_text(kSweep, "test.json");
  e.trials = 8;
  e.record.trajectories = 0;
  const TempFile path("gate.h5");
  run_sweep(e, options(path));
  const ResultsReader r(path);
  const SummaryVerdict plain = summarize_and_gate(r, SummaryOptions{}, {}, false);
  CHECK(!plain.gate);
  CHECK(plain.passed());
  CHECK(to_json(plain.doc) ==
        to_json(summarize(read_trial_table(r, SummaryOptions{}), SummaryOptions{})));
  // A rate above 1 is never met: the verdict fails, its table after summarize's.
  const SummaryVerdict judged =
      summarize_and_gate(r, SummaryOptions{}, {parse_expectation("rate > 1", "test")}, true);
  REQUIRE(judged.gate);
  CHECK(!judged.passed());
  CHECK(judged.doc.tables.size() == plain.doc.tables.size() + 1);
  CHECK(judged.doc.tables.back().id == "expectations");
  // Every summary table reads columns of /trials; a mistyped name is an error, not NaN.
  for (const SummaryTableDef& def : summary_tables())
    for (const std::string& c : def.columns) {
      INFO(def.id << " reads " << c);
      CHECK(column_index(c) >= 0);
    }
  CHECK_THROWS_WITH(read_trial_table(r, std::vector<std::string>{"status", "convreged"}),
                    "trial table: \"convreged\" is not a column of /trials (docs/columns.md)");
}
