// The checkerboard of measurement "rendered" (board_grid, rendered.hpp) and one detected frame
// at a pose (detect_frame, simulator.hpp: vsrobust_probe detector, the tests): compiled in every
// build, so that the loader's message about a target that is no board is the same with and
// without OpenCV.
#include <algorithm>
#include <cmath>
#include <vector>

#include "loop/rendered.hpp"
#include "maths/step_kernel.hpp"
#include "vsrobust/geometry.hpp"

namespace vsrobust::detail {

namespace {
// The distinct values of v (within tol), sorted.
std::vector<double> distinct(std::vector<double> v, double tol) {
  std::sort(v.begin(), v.end());
  std::vector<double> out;
  for (double x : v)
    if (out.empty() || x - out.back() > tol) out.push_back(x);
  return out;
}
int index_of(const std::vector<double>& v, double x, double tol) {
  for (std::size_t i = 0; i < v.size(); ++i)
    if (std::abs(v[i] - x) <= tol) return static_cast<int>(i);
  return -1;
}
}  // namespace

std::string board_grid(const Points& O, BoardGrid& g) {
  std::vector<double> xs, ys;
  double extent = 0;
  for (const auto& o : O) {
    xs.push_back(o.x());
    ys.push_back(o.y());
    extent = std::max({extent, std::abs(o.x()), std::abs(o.y())});
  }
  const double tol = 1e-9 * std::max(extent, 1.0);
  const std::vector<double> ux = distinct(xs, tol), uy = distinct(ys, tol);
  g = BoardGrid{};
  g.nx = static_cast<int>(ux.size());
  g.ny = static_cast<int>(uy.size());
  if (g.nx < 3 || g.ny < 3)
    return "must be the inner corners of a checkerboard, a regular grid of at least 3 x 3 "
           "points (here " +
           std::to_string(g.nx) + " x " + std::to_string(g.ny) + " distinct x and y values)";
  if (g.nx * g.ny != O.size())
    return "must be the inner corners of a checkerboard: " + std::to_string(O.size()) +
           " points on " + std::to_string(g.nx) + " x " + std::to_string(g.ny) +
           " distinct x and y values are no full grid";
  g.square = ux[1] - ux[0];
  g.x0 = ux[0];
  g.y0 = uy[0];
  const double step_tol = 1e-6 * g.square;
  for (std::size_t i = 1; i < ux.size(); ++i)
    if (std::abs(ux[i] - ux[i - 1] - g.square) > step_tol)
      return "must be the inner corners of a checkerboard: the x values are not evenly spaced";
  for (std::size_t i = 1; i < uy.size(); ++i)
    if (std::abs(uy[i] - uy[i - 1] - g.square) > step_tol)
      return "must be the inner corners of a checkerboard: the y spacing is not the x spacing " +
             std::to_string(g.square) + " m (square squares)";
  std::vector<int> seen(static_cast<std::size_t>(g.nx * g.ny), 0);
  for (const auto& o : O) {
    const int c = index_of(ux, o.x(), tol), r = index_of(uy, o.y(), tol);
    g.col.push_back(c);
    g.row.push_back(r);
    if (seen[static_cast<std::size_t>(r * g.nx + c)]++)
      return "must be the inner corners of a checkerboard: two points at one corner";
  }
  return "";
}

RelativePose exposure_pose(const LoopSetup& L, const LoopState& s, double tau) {
  const Vector3d& v_c = L.robot_exact ? s.v : s.v_applied;
  const Vector3d& w_c = L.robot_exact ? s.omega : s.omega_applied;
  RelativePose pose{s.R, s.x_f};
  const double vc[3] = {v_c.x(), v_c.y(), v_c.z()}, wc[3] = {w_c.x(), w_c.y(), w_c.z()};
  double v[3], w[3];
  camera_twist_of(!L.extrinsic_exact, L.effects.extrinsic_R, L.effects.extrinsic_t, vc, wc, v, w);
  pose_update_zoh(pose.R, pose.x_f, Vector3d(v[0], v[1], v[2]), Vector3d(w[0], w[1], w[2]),
                  -tau);  // (advance's update, backwards)
  return pose;
}

int exposure_subframes(const LoopSetup& L, const LoopState& s, const PixelSet& p,
                       const PixelSet& p_v) {
  const double T = L.options.render.exposure_s;
  if (!(T > 0)) return 0;
  PixelSet p0, p_v0;
  true_pixels(L, exposure_pose(L, s, T), p0, p_v0);
  double moved = 0;
  const auto widest = [&](const PixelSet& a, const PixelSet& b) {
    for (int i = 0; i < a.size() && i < b.size(); ++i) {
      const double d = (a[i].head<2>() - b[i].head<2>()).norm();
      if (std::isfinite(d)) moved = std::max(moved, d);
    }
  };
  widest(p0, p);
  widest(p_v0, p_v);
  if (!(moved > 0)) return 0;  // (at rest: the frame as without motion blur)
  return static_cast<int>(std::clamp(std::ceil(moved / kSubFrameStep), 1.0, double{kMaxSubFrames}));
}

}  // namespace vsrobust::detail

namespace vsrobust {

DetectedFrame detect_frame(const LoopSetup& L, const RelativePose& pose, std::uint64_t frame,
                           bool tracked) {
  DetectedFrame f;
  LoopState s = initial_state(L, pose);
  true_pixels(L, pose, f.p_true, f.p_v_true);
  f.p = f.p_true;
  f.p_v = f.p_v_true;
  if (tracked) {
    s.tracking = true;
    s.detected_p = f.p_true;
    s.detected_p_v = f.p_v_true;
  }
  f.found = detail::render_and_detect(L, s, frame, f.p, f.p_v);
  return f;
}

}  // namespace vsrobust
