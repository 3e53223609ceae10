#include "experiment/did_you_mean.hpp"

#include <algorithm>
#include <string>
#include <vector>

namespace vsrobust {

namespace {
std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j)
      cur[j] =
          std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1)});
    std::swap(prev, cur);
  }
  return prev[b.size()];
}
}  // namespace

std::string did_you_mean(const std::string& word, const std::vector<std::string>& options) {
  auto quoted = [](const std::vector<std::string>& v) {
    std::string s;
    for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", \"" : "\"") + v[i] + "\"";
    return s;
  };
  auto mean = [&](const std::vector<std::string>& v) {
    return std::string("; did you mean ") + (v.size() > 1 ? "one of " : "") + quoted(v) + "?";
  };
  std::vector<std::string> nearest;
  std::size_t best = ~std::size_t{0};
  for (const auto& o : options) {
    if (o.empty()) continue;
    const std::size_t d = edit_distance(word, o);
    if (d < best) nearest.clear();
    if (d <= best) {
      best = d;
      nearest.push_back(o);
    }
  }
  if (!nearest.empty() && best <= std::max<std::size_t>(2, word.size() / 3)) return mean(nearest);
  // The '_'-separated words of at least 3 letters.
  auto words = [](const std::string& s) {
    std::vector<std::string> out;
    std::size_t from = 0;
    for (std::size_t to = 0; to <= s.size(); ++to)
      if (to == s.size() || s[to] == '_') {
        if (to - from >= 3) out.push_back(s.substr(from, to - from));
        from = to + 1;
      }
    return out;
  };
  const std::vector<std::string> mine = words(word);
  std::vector<std::string> sharing, named;
  for (const auto& o : options) {
    if (o.empty()) continue;
    named.push_back(o);
    for (const std::string& w : words(o))
      if (std::find(mine.begin(), mine.end(), w) != mine.end()) {
        sharing.push_back(o);
        break;
      }
  }
  if (!sharing.empty()) return mean(sharing);
  return "; the names are " + quoted(named);
}

}  // namespace vsrobust
