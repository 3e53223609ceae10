#pragma once
// Named tolerances for the tests: why each is what it is.
namespace vsrobust::test {
constexpr double kMachine = 1e-12;       // algebraic identities in double precision
constexpr double kRotation = 1e-10;      // rotation matrices / quaternions after a few products
constexpr double kImageVsOracle = 1e-9;  // SPEC §3: both modes agree to ~1e-9 without noise
constexpr double kPrintedPixel = 0.01;   // the paper prints pixels to 0.01 px (issue 2: within 0.01)
constexpr double kPrintedGain = 0.005;   // the paper prints gains to 0.01
constexpr double kConverged = 1e-5;      // issue 2: ||q_v||, ||e|| < 1e-5 within 30 s
constexpr double kFineIntegration = 1e-9;  // RK4 with 1e5 sub-steps vs the exact update
}  // namespace vsrobust::test
