// A build without OpenCV (VSROBUST_RENDERED off): no rendered frames. The experiment loader
// refuses measurement "rendered" (rendered_available() is false), so render_and_detect is
// never reached.
#include <stdexcept>

#include "loop/rendered.hpp"

namespace vsrobust::detail {

bool rendered_available() { return false; }

bool render_and_detect(const LoopSetup&, LoopState&, std::uint64_t, PixelSet&, PixelSet&) {
  throw std::logic_error("measurement \"rendered\" in a build without VSROBUST_RENDERED");
}

const char* last_detection_failure() { return ""; }

std::vector<unsigned char> render_image(const LoopSetup&, const LoopState&, std::uint64_t) {
  throw std::logic_error("measurement \"rendered\" in a build without VSROBUST_RENDERED");
}

}  // namespace vsrobust::detail
