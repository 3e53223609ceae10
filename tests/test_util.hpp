#pragma once
// Helpers shared by the tests.
#include <unistd.h>

#include <filesystem>
#include <random>
#include <string>

#include "vsrobust/error.hpp"
#include "vsrobust/experiment.hpp"
#include "vsrobust/geometry.hpp"

namespace vsrobust::test {

/// A uniformly random unit vector.
inline Vector3d random_unit(std::mt19937_64& g) {
  std::normal_distribution<double> n;
  return Vector3d(n(g), n(g), n(g)).normalized();
}

/// The message of the ConfigError that loading `text` as an experiment raises, or "(no error)".
inline std::string error_of(const std::string& text) {
  try {
    load_experiment_text(text, "test.json");
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "(no error)";
}

/// A fresh path in the temporary directory, unique to this process (removed if it exists).
inline std::string temp_path(const std::string& name) {
  const std::filesystem::path p = std::filesystem::temp_directory_path() /
                                  ("vsrobust_test_" + std::to_string(::getpid()) + "_" + name);
  std::filesystem::remove(p);
  return p.string();
}

/// A temporary file path that is removed when the object goes out of scope, also when a
/// test fails (a REQUIRE unwinds the stack).
class TempFile {
 public:
  explicit TempFile(const std::string& name) : path_(temp_path(name)) {}
  ~TempFile() {
    std::error_code ec;
    std::filesystem::remove(path_, ec);
    std::filesystem::remove(path_ + ".lock", ec);
  }
  TempFile(const TempFile&) = delete;
  TempFile& operator=(const TempFile&) = delete;
  const std::string& path() const { return path_; }
  operator const std::string&() const { return path_; }

 private:
  std::string path_;
};

}  // namespace vsrobust::test
