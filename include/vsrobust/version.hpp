#pragma once
namespace vsrobust {
/// The project version, as in CMakeLists.txt.
const char* version();
}  // namespace vsrobust
