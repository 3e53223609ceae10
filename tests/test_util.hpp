#pragma once
// Helpers shared by the tests.
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <random>
#include <string>

#include "vsrobust/error.hpp"
#include "vsrobust/experiment.hpp"
#include "vsrobust/camera.hpp"
#include "vsrobust/geometry.hpp"
#include "vsrobust/simulator.hpp"

namespace vsrobust::test {

/// The true pixels of a loop's four target points and four vanishing points at the pose
/// (R, x_f) of F relative to F*.
inline void true_pixels(const LoopSetup& L, const Matrix3d& R, const Vector3d& x_f, PixelSet& p,
                        PixelSet& p_v) {
  p.resize(4);
  p_v.resize(4);
  for (int j = 0; j < 4; ++j) {
    p[j] = project(L.A, R * L.x_star[j] + x_f);
    p_v[j] = project(L.A, R * L.m_v_star[j]);
  }
}

/// The same bits, or both NaN (a NaN's sign and payload follow the compiler's order of the
/// operands, in the library's code as in the lanes': not part of the lanes' claim).
/// The closed-loop tests' options: a 1 ms period for 20 s, and a tight ball (1e-5 on ||q_v|| and
/// ||e||) held for 0.5 s, so a law's convergence is its own and not the tolerance's.
inline SimulationOptions quiet_options() {
  SimulationOptions o;
  o.dt = 0.001;
  o.t_max = 20;
  o.tol_qv = 1e-5;
  o.tol_e = 1e-5;
  o.dwell_s = 0.5;
  return o;
}

/// The same bits (memcmp: -0 is not +0, a NaN only its own payload).
inline bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

/// The same bits, or both NaN (whose sign and payload depend on operand order).
inline bool same_bits_or_nan(double a, double b) {
  return same_bits(a, b) || (std::isnan(a) && std::isnan(b));
}
/// The same, entry by entry, of two Eigen objects of one size.
template <class M>
bool same_bits_or_nan(const M& a, const M& b) {
  for (int i = 0; i < a.size(); ++i)
    if (!same_bits_or_nan(a.data()[i], b.data()[i])) return false;
  return true;
}

/// A uniformly random unit vector.
inline Vector3d random_unit(std::mt19937_64& g) {
  std::normal_distribution<double> n;
  return Vector3d{n(g), n(g), n(g)}.normalized();  // (braces: drawn in order on every compiler)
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
