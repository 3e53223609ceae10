#pragma once
// Helpers shared by the tests.
#include <unistd.h>

#include <filesystem>
#include <random>
#include <string>

#include "vsrobust/geometry.hpp"

namespace vsrobust::test {

/// A uniformly random unit vector.
inline Vector3d random_unit(std::mt19937_64& g) {
  std::normal_distribution<double> n;
  return Vector3d(n(g), n(g), n(g)).normalized();
}

/// A fresh path in the temporary directory, unique to this process (removed if it exists).
inline std::string temp_path(const std::string& name) {
  const std::filesystem::path p =
      std::filesystem::temp_directory_path() / ("vsrobust_test_" + std::to_string(::getpid()) + "_" + name);
  std::filesystem::remove(p);
  return p.string();
}

}  // namespace vsrobust::test
