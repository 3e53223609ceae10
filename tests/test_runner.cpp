// The runner: determinism across thread counts and blocks, a trial reproduced on its own,
// the smoke sweep's summary.
#include <unistd.h>

#include <catch2/catch.hpp>
#include <cstring>
#include <filesystem>

#include "test_util.hpp"
#include "vsrobust/runner.hpp"
#include "vsrobust/summary.hpp"

using namespace vsrobust;
namespace fs = std::filesystem;

namespace {
using vsrobust::test::temp_path;
const char* kSweep = R"({"name": "determinism", "seed": 11, "trials": 60, "sampler": "random",
  "calibration": {"alpha_scale": {"dist": "loguniform", "min": 0.3, "max": 3}, "u0_offset_px": {"dist": "uniform", "min": -20, "max": 20}},
  "gains": {"k_v1": {"dist": "loguniform", "min": 1, "max": 20}},
  "initial_pose": {"rotation_angle_deg": {"dist": "uniform", "min": 0, "max": 60}, "translation_offset_m": 0.2},
  "scene": {"preset": "paper", "image_size": [400, 400]},
  "simulation": {"t_max": 4, "dt": 0.002, "pixel_noise_px": 0.001, "tol_qv": 1e-4, "tol_e": 1e-4, "dwell_s": 0.2},
  "record": {"trajectories": 2, "every": 50}})";

std::vector<TrialRow> run(const Experiment& e, int threads, std::int64_t block) {
  const std::string path = temp_path("t" + std::to_string(threads) + "_" + std::to_string(block) + ".h5");
  RunOptions o;
  o.output = path;
  o.threads = threads;
  o.block = block;
  o.progress = false;
  run_sweep(e, to_json(e).dump(), o);
  const ResultsReader r(path);
  auto rows = r.read_rows(0, r.rows());
  fs::remove(path);
  return rows;
}

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

void check_identical(const std::vector<TrialRow>& a, const std::vector<TrialRow>& b) {
  REQUIRE(a.size() == b.size());
  for (std::size_t i = 0; i < a.size(); ++i)
    for (std::size_t c = 0; c < trial_columns().size(); ++c) {
      INFO("row " << i << " column " << trial_columns()[c].name);
      CHECK(same_bits(column_value(a[i], c), column_value(b[i], c)));
    }
}
}  // namespace

TEST_CASE("rows are bitwise identical for 1, 2 and 3 threads and any block size", "[runner][determinism]") {
  const Experiment e = load_experiment_text(kSweep, "test.json");
  const auto one = run(e, 1, 256);
  check_identical(one, run(e, 2, 256));
  check_identical(one, run(e, 3, 7));
  int converged = 0;
  for (const auto& r : one) converged += r.converged;
  CHECK(converged > 0);  // the sweep is not trivially failing
}

TEST_CASE("a trial run on its own reproduces its row in the sweep", "[runner][determinism]") {
  const Experiment e = load_experiment_text(kSweep, "test.json");
  const auto rows = run(e, 2, 16);
  const TrialSampler s(e);
  for (std::int64_t k : {0, 17, 59}) {
    const TrialRow alone = run_trial(e, s, k);
    check_identical({alone}, {rows[static_cast<std::size_t>(k)]});
  }
}

TEST_CASE("run refuses an existing file without --force and creates nothing for a bad pose set", "[runner][errors]") {
  const Experiment e = load_experiment_text(kSweep, "test.json");
  const std::string path = temp_path("exists.h5");
  RunOptions o;
  o.output = path;
  o.progress = false;
  Experiment small = e;
  small.trials = 3;
  run_sweep(small, to_json(small).dump(), o);
  CHECK_THROWS_WITH(run_sweep(small, to_json(small).dump(), o), Catch::Contains("use --force"));
  fs::remove(path);
  const Experiment never = load_experiment_text(
      R"({"trials": 5, "initial_pose": {"rotation_angle_deg": 170, "translation_offset_m": 80, "max_redraws": 50}})", "t");
  CHECK_THROWS_WITH(run_sweep(never, to_json(never).dump(), o), Catch::Contains("max_redraws"));
  CHECK_FALSE(fs::exists(path));
}

TEST_CASE("the smoke sweep runs and its summary is sane", "[runner][smoke]") {
  const Experiment e = load_experiment_file(std::string(VSROBUST_SOURCE_DIR) + "/experiments/smoke.json");
  const std::string path = temp_path("smoke.h5");
  RunOptions o;
  o.output = path;
  o.progress = false;
  const RunOutcome out = run_sweep(e, to_json(e).dump(), o);
  CHECK(out.trials == e.trials);
  const ResultsReader r(path);
  CHECK(r.complete());
  const Summary s = summarize(read_trial_table(r, "alpha_scale"), SummaryOptions{"alpha_scale", 5, false});
  CHECK(s.n == e.trials);
  CHECK(double(s.converged) / s.n > 0.9);          // this region converges (issue 2's sweep)
  CHECK(s.contradictions.empty());                 // no trial contradicts Theorem 1
  CHECK(s.bounds.counts[0][0] > 0);                // some trials satisfy (47)-(49)
  CHECK(s.bins.size() == 5);
  fs::remove(path);
}
