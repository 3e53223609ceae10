#pragma once
// The loop's trials side by side in SIMD lanes (lanes_step.hpp): simulate() for many trials at
// once, each trial's result to the bit what simulate() gives it (docs/performance.md, "The
// whole step in lanes"). Internal: the sweep's rows come through it.
#include <cstddef>

#include "vsrobust/simulator.hpp"

namespace vsrobust::detail {

/// Whether this build has the lanes' AVX2 code and this processor runs it.
bool lanes_avx2();

/// The trials a lane step runs at once on this processor: 4 with AVX2 (x86-64 built with GCC or
/// Clang), otherwise 2 (SSE2); 0 when the environment variable VSROBUST_LANES is "off" (every
/// trial through simulate()). Every build keeps its lanes, a -march=native one too
/// (docs/determinism.md). VSROBUST_LANES=2 asks for the two-lane code on any processor; unset,
/// "auto" or "4" take the widest this one runs. Read once, at the first call.
int loop_lanes();

/// Where simulate_lanes takes its trials from, one at a time as lanes free up.
class LaneSource {
 public:
  virtual ~LaneSource() = default;
  /// The next trial: its setup (which the source keeps until done() for it), its initial pose
  /// and an id for done(); false when there is none left.
  virtual bool next(const LoopSetup*& setup, RelativePose& pose, std::size_t& id) = 0;
  /// Trial id's result: simulate(*setup, pose) (no trajectory), to the bit.
  virtual void done(std::size_t id, const RunResult& result) = 0;
};

/// Runs every trial of the source: the ones on the fast path of lanes_step.hpp (lanes_pack.hpp's
/// fast_path: N target points and M vanishing directions with the minimal homographies or the
/// DLT, image mode, the lenses, noise, quantization, latency, an extrinsic error, any frame rate,
/// any law that runs) that share the first eligible one's scene and options are
/// stepped in loop_lanes() lanes (a lane whose run ends takes the source's next trial, which may
/// wait for its frame's phase: simulate_lanes.cpp), the others one by one through simulate().
/// The same bits as simulate() either way (tested: tests/test_lanes_step.cpp, and the
/// regression digests on every path).
void simulate_lanes(LaneSource& source);

/// One evaluation of a frame map (local_stability.cpp's FrameMap) on the lanes: the poses
/// (R[j], x_f[j]) of its slots j = 0 .. latency_frames; out its result.
struct MapRun {
  const Matrix3d* R;
  const Vector3d* x_f;
  Matrix3d R_out;
  Vector3d x_f_out;
  int status;              // -1: the map's steps completed; else the Status it stopped with
  std::uint64_t observes;  // observe() calls until then (the failing one included)
};

/// The frame map of FrameMap for each run, in lanes: from initial_state(L, {}), for j =
/// latency_frames .. 1 the slot j's pose observed at step (f0 - j) P (f0 = latency_frames, P =
/// frame_period_steps), then slot 0's from step f0 P observed and advanced P times; a run stops
/// where observe() returns a status or rejects the frame (Status::degenerate). The same bits
/// as observe() and advance() one run at a time. Returns false, doing nothing, where the lanes
/// do not run L (loop_lanes() 0, or L off their fast path).
bool frame_map_lanes(const LoopSetup& L, MapRun* runs, std::size_t n);

/// results[i] = simulate(*setups[i], poses[i]) for i < n, through simulate_lanes.
void simulate_lanes(const LoopSetup* const* setups, const RelativePose* poses, RunResult* results,
                    std::size_t n);

}  // namespace vsrobust::detail
