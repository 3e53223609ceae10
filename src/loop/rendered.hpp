#pragma once
// Measurement "rendered" (docs/rendered.md): each camera frame drawn at the true pose through
// the true A and lens (the target as a checkerboard whose inner corners are the target points,
// the distant features as Gaussian blobs, defocus blur, sensor noise, 8-bit grey levels) and
// measured by a corner detector (OpenCV's findChessboardCornersSB, then cornerSubPix seeded by
// the previous frame's detections) and sub-pixel blob centroids. Only src/loop/rendered.cpp
// includes OpenCV; a build without it (VSROBUST_RENDERED off) has src/loop/rendered_none.cpp
// instead.
#include <cstdint>
#include <string>
#include <vector>

#include "vsrobust/simulator.hpp"

namespace vsrobust::detail {

/// The depth of a distant feature's blob at its centre, grey levels (dark on the light paper).
constexpr double kBlobDepth = 150;
/// The blob detector weighs a pixel by its depth below the paper less 3 sensor sigmas; isolated
/// blobs fail its spread test once that threshold nears the blurred blob's depth D = kBlobDepth
/// sb^2 / (sb^2 + blur^2) (the noise widens the weights at the rim: from 3 sigma / D ~ 0.55 on,
/// docs/rendered.md). The loader refuses 3 sensor_noise >= kMaxBlobThreshold D.
constexpr double kMaxBlobThreshold = 0.5;

/// Whether this build renders frames (CMake option VSROBUST_RENDERED, on when OpenCV is found).
bool rendered_available();

/// The checkerboard whose inner corners are the target points O (z = 0): nx x ny points on a
/// regular grid of one spacing `square` in x and y; point i is the corner (col[i], row[i]),
/// at (x0 + col square, y0 + row square). The board has (nx + 1) x (ny + 1) squares.
struct BoardGrid {
  int nx = 0, ny = 0;
  double square = 0, x0 = 0, y0 = 0;
  FixedVector<int, kMaxPoints> col, row;
};

/// The board of the points O, or why they are no checkerboard's inner corners ("" when they
/// are): a regular grid of at least 3 x 3 points (OpenCV's chessboard detector needs 3 x 3).
std::string board_grid(const Points& O, BoardGrid& grid);

/// Motion blur (render.exposure_s, docs/rendered.md): the exposure [t - exposure_s, t] ends at
/// the frame's time t, within the hold of the last command (the loader keeps it no longer than
/// the frame period). The camera's pose tau seconds before the state s: s moved back along the
/// camera's twist, held over the exposure (the held command through the extrinsic error; with
/// the robot's velocity loop, its applied twist at t), by the exact SE(3) update of advance.
RelativePose exposure_pose(const LoopSetup& L, const LoopState& s, double tau);

/// The sub-frames a frame averages: enough that no feature moves more than kSubFrameStep px
/// from one to the next (the largest displacement of a target or vanishing pixel p, p_v of s
/// over the exposure, start to end), at most kMaxSubFrames; 0 without motion blur (exposure_s
/// 0) or motion (the camera at rest): the frame is drawn at s as without motion blur. Sub-frame
/// j of N is drawn at exposure_pose(tau = exposure_s (j + 1/2) / N): the midpoint rule,
/// symmetric about the mid-exposure.
constexpr double kSubFrameStep = 0.25;  // px
constexpr int kMaxSubFrames = 64;
int exposure_subframes(const LoopSetup& L, const LoopState& s, const PixelSet& p,
                       const PixelSet& p_v);

/// The 8-bit frame render_and_detect draws at the state s (row-major, width x height): the
/// tests' view of the image. A build without OpenCV throws std::logic_error.
std::vector<unsigned char> render_image(const LoopSetup& L, const LoopState& s,
                                        std::uint64_t frame);

/// Why the calling thread's last render_and_detect failed, in words ("" when it succeeded):
/// vsrobust_probe detector --starts tells the rejected first frames apart with it.
const char* last_detection_failure();

/// Render frame `frame` of a run at the state s (true pose) and detect: on entry p, p_v are the
/// true (distorted) pixels of the target and vanishing points, on return the detected ones.
/// false: the detector failed (a rejected frame, Rejection::not_detected); s.detected_p,
/// s.detected_p_v and s.tracking keep the detector's state between frames.
bool render_and_detect(const LoopSetup& L, LoopState& s, std::uint64_t frame, PixelSet& p,
                       PixelSet& p_v);

}  // namespace vsrobust::detail

namespace vsrobust {

/// One frame of measurement "rendered" at `pose` (docs/rendered.md): drawn through the true A
/// and lens with L.options.render's blur and sensor noise (the noise keyed by L.noise and
/// `frame`), and detected. tracked: as a tracker at rest, cornerSubPix and the blob centroids
/// seeded by the true pixels; otherwise from scratch (findChessboardCornersSB). p_true, p_v_true:
/// the true (distorted) pixels, true_pixels; p, p_v: the detections (found: the detector did
/// not fail). A build without OpenCV (whose loader refuses "rendered") throws std::logic_error.
/// (src/loop/rendered_board.cpp; vsrobust_probe detector and the tests use it)
struct DetectedFrame {
  bool found = false;
  PixelSet p_true, p_v_true, p, p_v;
};
DetectedFrame detect_frame(const LoopSetup& L, const RelativePose& pose, std::uint64_t frame,
                           bool tracked);

}  // namespace vsrobust
