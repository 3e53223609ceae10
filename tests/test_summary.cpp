// Summaries on hand-made tables of known counts.
#include <catch2/catch.hpp>

#include "vsrobust/summary.hpp"

using namespace vsrobust;
using Catch::Contains;

TEST_CASE("Wilson and Clopper-Pearson 95% intervals match reference values", "[summary]") {
  // 8 of 10: Wilson [0.4902, 0.9433], Clopper-Pearson [0.4439, 0.9748] (standard tables).
  const Interval w = wilson_interval(8, 10), cp = clopper_pearson_interval(8, 10);
  CHECK(w.lo == Approx(0.4902).margin(1e-4));
  CHECK(w.hi == Approx(0.9433).margin(1e-4));
  CHECK(cp.lo == Approx(0.4439).margin(1e-4));
  CHECK(cp.hi == Approx(0.9748).margin(1e-4));
  CHECK(clopper_pearson_interval(0, 10).lo == 0);
  CHECK(clopper_pearson_interval(10, 10).hi == 1);
}

TEST_CASE("summarize a hand-made table of known counts gives the known table", "[summary]") {
  // 10 trials: cond_49 holds for 0..3 (all converge), (47) only for 4..7 (4, 5 converge),
  // (47) fails for 8, 9 (neither converges); trial 8 is a timeout still decaying.
  TrialTable t;
  for (int k = 0; k < 10; ++k) {
    const bool c = k < 6;
    t.trial.push_back(k);
    t.converged.push_back(c);
    t.status.push_back(c ? 0 : (k == 8 || k == 6 ? 1 : 4));
    t.cond_47.push_back(k < 8);
    t.cond_49.push_back(k < 4);
    t.cond_49_true.push_back(k < 5 || k == 7);  // trial 7 fails where the true-value form holds
    t.margin_kv1.push_back(1.0 + k);
    t.margin_kv2.push_back(2.0);
    t.lambda0.push_back(k < 8 ? 0.5 : -0.1);
    t.decay_rate.push_back(k == 8 ? 0.5 : 0.0);
    t.by.push_back(k < 5 ? 1.0 : 2.0);
  }
  t.by_name = "alpha_scale";
  t.total_trials = 10;
  const Summary s = summarize(t, SummaryOptions{"alpha_scale", 10, false});
  CHECK(s.n == 10);
  CHECK(s.converged == 6);
  CHECK(s.status_counts[0] == 6);
  CHECK(s.status_counts[1] == 2);
  CHECK(s.status_counts[4] == 2);
  CHECK(s.timeouts_decaying == 1);
  CHECK(s.bounds.counts[0][0] == 4);
  CHECK(s.bounds.counts[0][1] == 0);
  CHECK(s.bounds.counts[1][0] == 2);
  CHECK(s.bounds.counts[1][1] == 2);
  CHECK(s.bounds.counts[2][0] == 0);
  CHECK(s.bounds.counts[2][1] == 2);
  CHECK(s.contradictions.empty());
  REQUIRE(s.contradictions_true.size() == 1);
  CHECK(s.contradictions_true[0] == 7);
  REQUIRE(s.bins.size() == 2);  // two distinct values: one bin each
  CHECK(s.bins[0].n == 5);
  CHECK(s.bins[0].converged == 5);
  CHECK(s.bins[1].converged == 1);
  CHECK(s.margins[0][0].q[2] == Approx(3.5));  // median Kv1 margin of trials 0..5
  const std::string md = render_markdown(s);
  CHECK_THAT(md, Contains("| 10 | 6 | 60.00% |"));
  CHECK_THAT(md, Contains("FAILED although (47)-(49) with the true"));
  CHECK_THAT(md, Contains("Of the 2 timeouts, 1 still had V decaying"));
  const auto j = render_json(s);
  CHECK(j["converged"] == 6);
  CHECK(j["clopper_pearson_95"].size() == 2);
  CHECK_THAT(render_csv(s), Contains("overall,all,converged,6"));
}

TEST_CASE("quantile bins put equal counts in each bin, equal-width bins split the range", "[summary]") {
  TrialTable t;
  for (int k = 0; k < 100; ++k) {
    t.trial.push_back(k);
    t.converged.push_back(k % 2);
    t.status.push_back(k % 2 ? 0 : 1);
    t.cond_47.push_back(1);
    t.cond_49.push_back(0);
    t.cond_49_true.push_back(0);
    t.margin_kv1.push_back(1);
    t.margin_kv2.push_back(1);
    t.lambda0.push_back(1);
    t.decay_rate.push_back(0);
    t.by.push_back(k * k);  // skewed
  }
  t.by_name = "x";
  const Summary q = summarize(t, SummaryOptions{"x", 4, false});
  REQUIRE(q.bins.size() == 4);
  for (const Bin& b : q.bins) CHECK(b.n == 25);
  const Summary w = summarize(t, SummaryOptions{"x", 4, true});
  REQUIRE(w.bins.size() == 4);
  CHECK(w.bins[0].n == 50);  // k*k < 2450.25 for k <= 49
}

TEST_CASE("a failure where (47)-(49) hold with a too long control period is a sampled-data instability, not a contradiction", "[summary]") {
  TrialTable t;
  for (int k = 0; k < 2; ++k) {
    t.trial.push_back(k);
    t.converged.push_back(0);
    t.status.push_back(4);
    t.cond_47.push_back(1);
    t.cond_49.push_back(1);
    t.cond_49_true.push_back(1);
    t.margin_kv1.push_back(2);
    t.margin_kv2.push_back(2);
    t.lambda0.push_back(1);
    t.decay_rate.push_back(0);
    t.dt_gain.push_back(k == 0 ? 3.0 : 0.01);  // trial 0: dt (Kv1 + Kv2) sigma_max / z1* = 3
  }
  const Summary s = summarize(t, SummaryOptions{});
  CHECK(s.sampled_instabilities == std::vector<std::int64_t>{0});
  CHECK(s.contradictions == std::vector<std::int64_t>{1});
  CHECK_THAT(render_markdown(s), Contains("sampled-data instability"));
}
