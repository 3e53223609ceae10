#pragma once
// Counter-based random numbers: every draw is a pure function of (seed, trial, stream,
// counter), so a trial's numbers do not depend on thread count, rank count or scheduling.
// The generator is Philox4x64-10 (Salmon et al., SC'11) from Debian's librandom123-dev.
#include <array>
#include <cstdint>

namespace vsrobust {

/// Streams keep the uses of one trial's randomness apart.
enum class Stream : std::uint64_t {
  kSampler = 1,      // the sampled parameters (random sampler, LHS permutations, scrambling)
  kInitialPose = 2,  // rotation axis, translation direction, rejection redraws
  kPixelNoise = 3,   // Gaussian pixel noise, counter = step
  kBoundary = 4,     // the direction of a boundary search
  kExtrinsic = 5,    // the axis of the extrinsic rotation error and the lever-arm direction
  kRenderNoise = 6,  // rendered frames' sensor noise, counter = frame (W H / 4) + pixel / 4
  kOutliers = 7,     // gross pixel errors (simulation.outliers), counter = step (N + M) + pixel
  kRansac = 8,       // RANSAC's minimal subsets, counter = set iterations + iteration
};

/// Four uniforms in (0, 1) (53-bit, never 0 or 1) for (seed, trial, stream, counter).
std::array<double, 4> uniform4(std::uint64_t seed, std::uint64_t trial, Stream stream,
                               std::uint64_t counter);

/// Four standard normals (Box-Muller on uniform4).
std::array<double, 4> normal4(std::uint64_t seed, std::uint64_t trial, Stream stream,
                              std::uint64_t counter);

/// A sequential view on one (seed, trial, stream): next() walks the counter.
class CounterRng {
 public:
  CounterRng(std::uint64_t seed, std::uint64_t trial, Stream stream)
      : seed_(seed), trial_(trial), stream_(stream) {}
  double uniform();  // in (0, 1)
  double normal();
  std::uint64_t draws() const { return counter_ * 4 + (4 - left_) % 4; }

 private:
  std::uint64_t seed_, trial_;
  Stream stream_;
  std::uint64_t counter_ = 0;
  std::array<double, 4> buf_{};
  int left_ = 0;
};

/// Inverse of the standard normal CDF (Acklam's rational approximation with one Halley step:
/// relative error below 1e-15 over (0, 1)).
double normal_quantile(double p);
/// Standard normal CDF.
double normal_cdf(double x);

}  // namespace vsrobust
