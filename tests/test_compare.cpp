// compare: pairs by trial and controller, refuses different draws naming the columns, McNemar
// on the discordant pairs, the inputs that differ; export: the per-trial CSV.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdlib>
#include <sstream>

#include "test_util.hpp"
#include "tolerances.hpp"
#include "vsrobust/compare.hpp"
#include "vsrobust/error.hpp"
#include "vsrobust/experiment.hpp"
#include "vsrobust/export.hpp"

using namespace vsrobust;
using Catch::Contains;
using vsrobust::test::kCountRate;
using vsrobust::test::TempFile;

namespace {
// Trial k with a sampled calibration; converged where converges(k).
TrialRow row(std::int64_t k, bool converged, double k_v1 = 2) {
  TrialRow r;
  r.trial = k;
  r.run.status = converged ? Status::converged : Status::timeout;
  r.run.converged = converged;
  r.run.t_conv = converged ? 1.5 : std::nan("");
  r.cond.at11 = 1.0 + 0.01 * static_cast<double>(k);
  r.in.alpha_scale = 1.0 + 0.01 * static_cast<double>(k);
  r.in.init_angle_deg = 10;
  r.in.gains.k_v1 = k_v1;
  return r;
}
// A file as a sweep writes it: its `seed` and `trials` attributes agree with its config (every
// reader validates that); the rows are the first of the sweep's trials.
void write(const std::string& path, const std::string& config, const std::vector<TrialRow>& rows,
           std::uint64_t seed = 1) {
  nlohmann::json j = nlohmann::json::parse(config);
  j["seed"] = seed;
  const Experiment e = load_experiment(j);
  ResultsWriter w = ResultsWriter::create(path, j.dump(), seed, TrialSampler(e).trials(), true);
  w.append(rows);
  w.set_complete();
}
}  // namespace

TEST_CASE(
    "compare: paired rates, McNemar's exact test of the flips, a significant regression, the "
    "inputs that differ",
    "[compare]") {
  const TempFile base("base.h5"), next("next.h5");
  std::vector<TrialRow> a, b;
  for (int k = 0; k < 40; ++k) {
    a.push_back(row(k, k < 36));                  // 36 of 40
    b.push_back(row(k, k < 20 || k == 39, 5.0));  // 21 of 40: 16 lost, 1 gained
  }
  write(base, R"({"gains": {"k_v1": 2}})", a);
  write(next, R"({"gains": {"k_v1": 5}})", b);
  const CompareResult c =
      compare_results(ResultsReader(base), ResultsReader(next), kDefaultAlpha, "base", "new");
  CHECK(c.regression);
  const Table& rates = c.doc.tables.at(0);
  REQUIRE(rates.id == "rates");
  CHECK(rates.at(0, "pairs").n == 40);
  CHECK(rates.at(0, "base_converged").n == 36);
  CHECK(rates.at(0, "new_converged").n == 21);
  CHECK(rates.at(0, "lost").n == 16);
  CHECK(rates.at(0, "gained").n == 1);
  CHECK(rates.at(0, "mcnemar_p").x == Approx(mcnemar_exact_p(16, 1)).epsilon(kCountRate));
  CHECK(rates.at(0, "new_wilson_95").x == wilson_interval(21, 40).lo);
  CHECK(rates.at(0, "verdict").s == "NEW worse");
  const Table& inputs = c.doc.tables.at(1);
  REQUIRE(inputs.id == "inputs");
  CHECK(inputs.at(0, "input").s == "config /gains/k_v1");
  CHECK(inputs.at(1, "input").s == "column k_v1");
  CHECK(inputs.at(1, "pairs_differing").n == 40);
  const Table& flips = c.doc.tables.at(2);
  CHECK(flips.at(0, "trials").list.size() == 16);
  CHECK(flips.at(1, "trials").list == std::vector<std::int64_t>{39});
  // The other way round it is an improvement, not a regression.
  const CompareResult back =
      compare_results(ResultsReader(next), ResultsReader(base), kDefaultAlpha, "new", "base");
  CHECK_FALSE(back.regression);
  CHECK(back.doc.tables.at(0).at(0, "verdict").s == "NEW better");
  // Not significant at a strict enough level.
  CHECK_FALSE(
      compare_results(ResultsReader(base), ResultsReader(next), 1e-6, "base", "new").regression);
  CHECK_THAT(to_markdown(c.doc), Contains("NEW converges significantly less often than BASE"));
}

TEST_CASE(
    "compare refuses two sweeps whose calibration or initial-pose draws differ, naming the columns",
    "[compare]") {
  const TempFile base("base2.h5"), next("next2.h5");
  std::vector<TrialRow> a, b;
  for (int k = 0; k < 10; ++k) {
    a.push_back(row(k, true));
    b.push_back(row(k, true));
    if (k >= 7) b.back().cond.at11 += 0.5;
    b.back().in.init_angle_deg = 20;
  }
  write(base, "{}", a, 1);
  write(next, "{}", b, 2);
  CHECK_THROWS_AS(
      compare_results(ResultsReader(base), ResultsReader(next), kDefaultAlpha, "A", "B"),
      InputError);
  CHECK_THROWS_WITH(
      compare_results(ResultsReader(base), ResultsReader(next), kDefaultAlpha, "A", "B"),
      Contains("A and B are not the same sampled trials (seeds 1 and 2)") &&
          Contains("at11 (3 of 10 pairs, first trial 7") &&
          Contains("init_angle_deg (10 of 10 pairs") && !Contains("alpha_scale"));
}

TEST_CASE("compare pairs only the trials in both files and refuses when there is none",
          "[compare]") {
  const TempFile base("base3.h5"), next("next3.h5"), other("other3.h5");
  write(base, "{}", {row(0, true), row(1, true), row(2, false)});
  write(next, "{}", {row(0, true), row(1, false)});
  const CompareResult c =
      compare_results(ResultsReader(base), ResultsReader(next), kDefaultAlpha, "a", "b");
  CHECK(c.doc.tables.at(0).at(0, "pairs").n == 2);
  CHECK(c.doc.tables.at(1).rows.empty());  // the same inputs
  CHECK_THAT(c.doc.tables.at(1).notes.at(0).text, Contains("same inputs"));
  TrialRow moved = row(0, true);
  moved.trial = 5;
  write(other, "{}", {moved});
  CHECK_THROWS_WITH(
      compare_results(ResultsReader(base), ResultsReader(other), kDefaultAlpha, "a", "c"),
      Contains("no trial of one controller is in both files"));
}

TEST_CASE("export: one CSV line per row, statuses and controllers by name, reals exact, NaN empty",
          "[export]") {
  const TempFile path("export.h5");
  TrialRow r = row(0, false);
  r.in.gains.k_v2 = 0.1;
  r.controller = ControllerKind::axis_angle;
  write(path, "{}", {row(3, true), r});
  std::ostringstream out;
  write_trials_csv(ResultsReader(path), out);
  std::istringstream in(out.str());
  std::string header, first, second, extra;
  std::getline(in, header);
  std::getline(in, first);
  std::getline(in, second);
  CHECK_FALSE(std::getline(in, extra));
  CHECK_THAT(header, Catch::StartsWith("trial,controller,status,converged,t_conv,"));
  CHECK_THAT(first, Catch::StartsWith("3,quaternion,converged,1,1.5,"));
  CHECK_THAT(second, Catch::StartsWith("0,axis_angle,timeout,0,,"));  // t_conv NaN: empty
  CHECK_THAT(second, Contains(",0.10000000000000001,"));  // 17 digits: reads back exactly
}

TEST_CASE(
    "compare's refusal prints two values that differ with the digits that show it (format_apart)",
    "[compare]") {
  for (double a : {-0.028095, 1.0, 123456.789, 1e-300}) {
    const double b = std::nextafter(a, 1e308);
    const auto [sa, sb] = format_apart(a, b);
    CHECK(sa != sb);
    CHECK(std::strtod(sa.c_str(), nullptr) < std::strtod(sb.c_str(), nullptr));
    CHECK(format_apart(a, a).first == format_number(a, 6));
  }
  CHECK(format_apart(-0.028095, -0.0280951).first == "-0.028095");
  CHECK(format_apart(-0.028095, -0.0280951).second == "-0.0280951");
  const TempFile base("base4.h5"), next("next4.h5");
  std::vector<TrialRow> a, b;
  for (int k = 0; k < 4; ++k) {
    a.push_back(row(k, true));
    b.push_back(row(k, true));
  }
  a[2].cond.at13 = -0.028095;
  b[2].cond.at13 = std::nextafter(-0.028095, 0.0);  // one ulp apart: equal to 6 digits
  write(base, "{}", a, 1);
  write(next, "{}", b, 2);
  CHECK_THROWS_WITH(
      compare_results(ResultsReader(base), ResultsReader(next), kDefaultAlpha, "A", "B"),
      Contains("at13 (1 of 4 pairs, first trial 2: -0.028095 vs -0.02809499999999999)"));
}
