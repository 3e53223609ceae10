#include "vsrobust/sensitivity.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "vsrobust/random.hpp"

namespace vsrobust {

namespace {
struct Estimate {
  std::vector<double> first, total;
};

// The estimators over the groups listed in `groups` (with repetition, for the bootstrap).
Estimate estimate(const std::vector<double>& f, std::size_t d, const std::vector<std::size_t>& groups) {
  const std::size_t w = d + 2;
  const double n = static_cast<double>(groups.size());
  double mean = 0;
  for (std::size_t g : groups) mean += f[g * w] + f[g * w + 1];
  mean /= 2 * n;
  double var = 0;
  for (std::size_t g : groups) var += (f[g * w] - mean) * (f[g * w] - mean) + (f[g * w + 1] - mean) * (f[g * w + 1] - mean);
  var /= 2 * n - 1;
  Estimate e;
  e.first.assign(d, 0);
  e.total.assign(d, 0);
  for (std::size_t g : groups) {
    const double fa = f[g * w], fb = f[g * w + 1];
    for (std::size_t i = 0; i < d; ++i) {
      const double fabi = f[g * w + 2 + i];
      e.first[i] += fb * (fabi - fa);
      e.total[i] += (fa - fabi) * (fa - fabi);
    }
  }
  for (std::size_t i = 0; i < d; ++i) {
    e.first[i] = var > 0 ? e.first[i] / n / var : 0.0;
    e.total[i] = var > 0 ? e.total[i] / (2 * n) / var : 0.0;
  }
  return e;
}

double percentile(std::vector<double> v, double p) {
  std::sort(v.begin(), v.end());
  const double pos = p * static_cast<double>(v.size() - 1);
  const auto i = static_cast<std::size_t>(pos);
  const double fr = pos - static_cast<double>(i);
  return i + 1 < v.size() ? v[i] * (1 - fr) + v[i + 1] * fr : v[i];
}
}  // namespace

std::vector<SobolIndex> sobol_indices(const std::vector<double>& f, std::size_t d,
                                      const std::vector<std::string>& names, int bootstrap, std::uint64_t seed) {
  const std::size_t groups = f.size() / (d + 2);
  std::vector<std::size_t> all(groups);
  for (std::size_t g = 0; g < groups; ++g) all[g] = g;
  const Estimate point = estimate(f, d, all);
  std::vector<std::vector<double>> bf(d), bt(d);
  std::vector<std::size_t> resample(groups);
  for (int b = 0; b < bootstrap; ++b) {
    CounterRng rng(seed, static_cast<std::uint64_t>(b), Stream::kSampler);
    for (auto& g : resample) g = std::min(groups - 1, static_cast<std::size_t>(rng.uniform() * static_cast<double>(groups)));
    const Estimate e = estimate(f, d, resample);
    for (std::size_t i = 0; i < d; ++i) {
      bf[i].push_back(e.first[i]);
      bt[i].push_back(e.total[i]);
    }
  }
  std::vector<SobolIndex> out(d);
  for (std::size_t i = 0; i < d; ++i) {
    out[i].name = i < names.size() ? names[i] : "x" + std::to_string(i + 1);
    out[i].first = point.first[i];
    out[i].total = point.total[i];
    if (bootstrap > 1) {
      out[i].first_lo = percentile(bf[i], 0.025);
      out[i].first_hi = percentile(bf[i], 0.975);
      out[i].total_lo = percentile(bt[i], 0.025);
      out[i].total_hi = percentile(bt[i], 0.975);
    }
  }
  return out;
}

std::string sensitivity_markdown(const std::vector<SobolIndex>& s, const std::string& output, std::int64_t groups) {
  std::ostringstream o;
  o << "## Sobol indices of " << output << " (Saltelli, " << groups << " base points, bootstrap 95% intervals)\n\n"
    << "| parameter | first order S_i | 95% | total ST_i | 95% |\n|:---|---:|:---:|---:|:---:|\n";
  char b[256];
  for (const SobolIndex& x : s) {
    std::snprintf(b, sizeof b, "| %s | %.3f | [%.3f, %.3f] | %.3f | [%.3f, %.3f] |\n", x.name.c_str(), x.first,
                  x.first_lo, x.first_hi, x.total, x.total_lo, x.total_hi);
    o << b;
  }
  return o.str();
}

nlohmann::json sensitivity_json(const std::vector<SobolIndex>& s, const std::string& output, std::int64_t groups) {
  nlohmann::json j = {{"output", output}, {"base_points", groups}, {"indices", nlohmann::json::array()}};
  for (const SobolIndex& x : s)
    j["indices"].push_back({{"parameter", x.name}, {"first", x.first}, {"first_95", {x.first_lo, x.first_hi}},
                            {"total", x.total}, {"total_95", {x.total_lo, x.total_hi}}});
  return j;
}

}  // namespace vsrobust
