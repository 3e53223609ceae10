#pragma once
// The statistics of the summaries, the stop rule and the comparisons: binomial intervals,
// McNemar's exact test, quantiles, and the Kaplan-Meier estimate of a settling-time
// distribution with right-censored observations.
#include <array>
#include <cstdint>
#include <vector>

namespace vsrobust {

struct Interval {
  double lo = 0, hi = 0;
};
/// 95% Wilson score interval for k successes in n ([0, 1] for n = 0); ConfigError unless
/// 0 <= k <= n (as clopper_pearson_interval).
Interval wilson_interval(std::int64_t k, std::int64_t n, double z = 1.959963984540054);
/// Clopper-Pearson (exact) interval at level 1 - alpha.
Interval clopper_pearson_interval(std::int64_t k, std::int64_t n, double alpha = 0.05);
/// McNemar's exact two-sided p-value for discordant counts b, c (the binomial test of b
/// against b + c trials at 1/2).
double mcnemar_exact_p(std::int64_t b, std::int64_t c);

/// The p-quantile of v by linear interpolation between order statistics (v non-empty).
double quantile(std::vector<double> v, double p);

/// The 5, 25, 50, 75 and 95 % quantiles of the finite values of a sample.
struct Quantiles {
  std::int64_t n = 0;         // finite values
  std::array<double, 5> q{};  // NaN when n = 0
};
constexpr std::array<double, 5> kQuantileLevels = {0.05, 0.25, 0.5, 0.75, 0.95};
Quantiles quantiles_of(const std::vector<double>& v);

/// How one trial enters the Kaplan-Meier estimate of P(settled by t): it settled at t, it was
/// right-censored at t (still settling when the run stopped), or it never settles (a failure:
/// its settling time is infinite and observed, so it stays in the risk set at every t).
enum class SettleKind { settled, censored, never };
struct SettleObservation {
  double t = 0;  // s; for `never` where its run ended (the follow-up), or NaN
  SettleKind kind = SettleKind::settled;
};

/// One step of the Kaplan-Meier curve, at a time where some trial settled.
struct KaplanMeierStep {
  double t = 0;              // the settling time t_i
  std::int64_t at_risk = 0;  // n_i: not settled and not censored before t_i (ties: censored at
                             // t_i are still at risk)
  std::int64_t settled = 0;  // d_i: settled at t_i
  double p_settled = 0;      // F(t_i) = 1 - S(t_i), S(t) = prod_{t_j <= t} (1 - d_j / n_j)
  double greenwood = 0;      // sum_{t_j <= t_i} d_j / (n_j (n_j - d_j)): Var S = S^2 * this
  Interval ci;               // 95% interval of F(t_i): Greenwood on log(-log S), inside [0, 1]
};

/// The Kaplan-Meier estimate of P(settled by t) (Kaplan & Meier 1958) with Greenwood's
/// variance (Greenwood 1926). The intervals are on log(-log S) (Kalbfleisch & Prentice):
/// S^exp(+-z sqrt(greenwood) / |ln S|); unlike the plain S +- z S sqrt(greenwood) they never
/// leave [0, 1] and cover better where S is near 0 or 1 or few trials are at risk. Where
/// S = 0 the interval of F is [1, 1].
struct KaplanMeier {
  std::vector<KaplanMeierStep> steps;  // one per distinct settling time, ascending
  std::int64_t n = 0, settled = 0, censored = 0, never = 0;
  double last_t = 0;  // the longest follow-up: the largest finite t of any kind (0 if none)
  /// F(t): the estimate at t (0 before the first step).
  double p_settled(double t) const;
  /// The first t where F reaches p (NaN: not reached within the follow-up).
  double quantile(double p) const;
};
/// A level p counts as reached where F >= p - kKaplanMeierLevelSlack (F is a product of
/// ratios: F = 1/2 exactly can round to 1/2 - 1e-16).
constexpr double kKaplanMeierLevelSlack = 1e-12;
KaplanMeier kaplan_meier(const std::vector<SettleObservation>& obs, double z = 1.959963984540054);

}  // namespace vsrobust
