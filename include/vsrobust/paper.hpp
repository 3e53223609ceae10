#pragma once
// Section 8 of the paper: the numbers it prints, and the same numbers computed here.
#include <array>
#include <string>

#include "vsrobust/scene.hpp"

namespace vsrobust {

/// The pixel table of §8 as printed; p_v4* is not printed (NaN).
struct PrintedPixels {
  std::array<Eigen::Vector2d, 4> p0, p_star, p_v0, p_v_star;
};
PrintedPixels printed_pixels();

/// The same pixels computed from the §8 scene with the errata of docs/paper.md.
PrintedPixels computed_pixels();

/// The sufficient gains (49) printed for simulation 1, 2, 3: (K_v1, K_v2).
Eigen::Vector2d printed_sufficient_gains(int simulation);

/// The paper's reproduction as a Markdown report (the `paper` command): pixel table, gains
/// with the errata explained, the three closed loops.
std::string paper_report();

}  // namespace vsrobust
