// An experiment read, written and listed: the distributions' quantile map, load_experiment
// (parse, then validate), to_json and the key list, all through the declarations of
// experiment_fields.hpp.
#include "vsrobust/experiment.hpp"

#include <algorithm>

#include "experiment/did_you_mean.hpp"
#include "experiment/experiment_fields.hpp"
#include "maths/elementary.hpp"
#include "vsrobust/random.hpp"

namespace vsrobust {

using nlohmann::json;

double Distribution::at(double u) const {
  switch (kind) {
    case Kind::fixed:
      return value;
    case Kind::uniform:
      return min + u * (max - min);
    case Kind::loguniform:
      return elementary::exp(elementary::log(min) +
                             u * (elementary::log(max) - elementary::log(min)));
    case Kind::normal: {
      if (!truncated) return mean + sd * normal_quantile(u);
      const double a = normal_cdf((min - mean) / sd), b = normal_cdf((max - mean) / sd);
      return std::clamp(mean + sd * normal_quantile(a + u * (b - a)), min, max);
    }
    case Kind::values: {
      const auto n = values.size();
      const auto i =
          std::min<std::size_t>(static_cast<std::size_t>(u * static_cast<double>(n)), n - 1);
      return values[i];
    }
  }
  return value;
}

// ---------------------------------------------------------------------------------------
// Reading, writing, listing.

namespace {
using decl::fail;
using decl::fmt;

// for sub-objects).
void check_keys(const json& j) {
  if (!j.is_object()) fail("/", j, "must be an object");
  decl::KeyList keys;
  Experiment defaults;
  decl::fields(keys, defaults);
  for (const auto& kv : j.items())
    if (std::find(keys.names().begin(), keys.names().end(), kv.key()) == keys.names().end())
      throw ConfigError("/" + kv.key() + ": unknown key" + did_you_mean(kv.key(), keys.names()));
}
}  // namespace

Experiment load_experiment(const json& j) {
  check_keys(j);
  Experiment e;
  e.trials_given = j.contains("trials");
  decl::JsonIn in(j, "");
  decl::fields(in, e);
  validate(e);
  return e;
}

Experiment load_experiment_text(const std::string& text, const std::string& source) {
  return load_experiment(parse_json_text(text, source));
}

void resolve_calibration_from(json& j, const std::string& base_dir) {
  if (!j.is_object() || !j.contains("calibration") || !j["calibration"].is_object()) return;
  json& from = j["calibration"]["from"];
  if (!from.is_string()) {
    if (from.is_null()) j["calibration"].erase("from");
    return;
  }
  const std::string shown = from.get<std::string>();
  const std::string file =
      base_dir.empty() || shown.empty() || shown[0] == '/' ? shown : base_dir + "/" + shown;
  from = decl::CalibrationFileCodec{}.write(
      read_camera_calibration(file, shown, "/calibration/from = " + json(shown).dump() + ": "));
}

Experiment load_experiment_file(const std::string& path) {
  json j = read_json_file(path);
  const std::size_t slash = path.find_last_of('/');
  resolve_calibration_from(j, slash == std::string::npos ? "" : path.substr(0, slash));
  return load_experiment(j);
}

json to_json(const Experiment& e) {
  Experiment copy = e;
  decl::JsonOut out;
  decl::fields(out, copy);
  return out.result();
}

std::vector<std::string> accepted_keys() {
  decl::KeyList keys;
  Experiment defaults;
  decl::fields(keys, defaults);
  std::vector<std::string> paths = keys.paths();
  std::sort(paths.begin(), paths.end());
  return paths;
}

}  // namespace vsrobust
