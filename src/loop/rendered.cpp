// Measurement "rendered" (rendered.hpp, docs/rendered.md): the only file that includes OpenCV.
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <mutex>
#include <vector>

#include "maths/elementary.hpp"
#include "loop/rendered.hpp"
#include "vsrobust/homography.hpp"
#include "vsrobust/random.hpp"

namespace vsrobust::detail {

bool rendered_available() { return true; }

namespace {

// Grey levels of the rendered scene (of 255): the board's dark and light squares (the paper
// around the board is light too); a blob's depth: kBlobDepth (rendered.hpp).
constexpr double kDark = 40, kLight = 215;
// A pixel that straddles an edge is the mean of kSamples samples in an N-rooks pattern (every
// sample in its own column and row of a kSamples x kSamples grid): an edge along a row or a
// column is then placed to 1/kSamples px, where a 4 x 4 grid placed it to 1/4 (a 0.15 px bias
// of cornerSubPix measured on the lab board).
constexpr int kSamples = 64, kRooksStep = 23;

// The sensor-to-pinhole map of a lens at the pixel corners (i - 1/2, j - 1/2), i <= W, j <= H:
// computed once per (A, lens, image size) and thread.
struct LensMap {
  Matrix3d A = Matrix3d::Zero();
  Lens lens;
  int W = 0, H = 0;
  std::vector<Eigen::Vector2d> node;
  bool same(const Matrix3d& A_, const Lens& l, int W_, int H_) const {
    return A == A_ && l.k1 == lens.k1 && l.k2 == lens.k2 && l.p1 == lens.p1 && l.p2 == lens.p2 &&
           W == W_ && H == H_;
  }
};

struct Buffers {
  cv::Mat_<float> img, sub;  // the frame; a sub-frame of motion blur
  cv::Mat_<unsigned char> grey;
  std::vector<int> code;
  LensMap lens;
};
thread_local Buffers buffers;
// Why the thread's last render_and_detect failed (last_detection_failure).
thread_local const char* failure = "";

// Pixel coordinates: the loop's image is [0, W] x [0, H] (pixel (i, j) centred at (i + 1/2,
// j + 1/2)), OpenCV's has pixel (i, j) centred at (i, j): the loop's u is OpenCV's u + 1/2.
constexpr double kHalf = 0.5;

// The sensor point (x, y) (OpenCV's coordinates) seen through the lens: the pinhole pixel it
// images, in the loop's (bilinear in the map of the corners; a zero lens: (x, y) + 1/2).
Eigen::Vector2d to_pinhole(const LensMap& m, bool zero, double x, double y) {
  if (zero) return {x + kHalf, y + kHalf};
  const double fx = std::clamp(x + 0.5, 0.0, m.W - 1e-9), fy = std::clamp(y + 0.5, 0.0, m.H - 1e-9);
  const int i = static_cast<int>(fx), j = static_cast<int>(fy);
  const double tx = fx - i, ty = fy - j;
  const auto at = [&](int a, int b) { return m.node[static_cast<std::size_t>(b * (m.W + 1) + a)]; };
  return (1 - ty) * ((1 - tx) * at(i, j) + tx * at(i + 1, j)) +
         ty * ((1 - tx) * at(i, j + 1) + tx * at(i + 1, j + 1));
}

// Which square of the board (or -1: the light paper around it) the pinhole pixel u sees;
// Ginv maps pixels to board coordinates (x, y, 1).
// The square of the board (or -1) at the board point (x, y).
int board_square(const BoardGrid& g, double x, double y) {
  const double cx = std::floor((x - g.x0) / g.square) + 1;
  const double cy = std::floor((y - g.y0) / g.square) + 1;
  if (!(cx >= 0 && cx <= g.nx && cy >= 0 && cy <= g.ny)) return -1;
  return static_cast<int>(cy) * (g.nx + 1) + static_cast<int>(cx);
}
int square_at(const Matrix3d& Ginv, const BoardGrid& g, const Eigen::Vector2d& u) {
  const Vector3d h = Ginv * Vector3d(u.x(), u.y(), 1.0);
  if (!(h.z() > 0)) return -1;
  return board_square(g, h.x() / h.z(), h.y() / h.z());
}
double grey_of(int code, const BoardGrid& g) {
  if (code < 0) return kLight;
  return ((code % (g.nx + 1)) + (code / (g.nx + 1))) % 2 == 0 ? kDark : kLight;
}

// A blob is told from the board's squares by its spread, the weighted mean squared distance
// of its weights from the centroid: a dark square or an edge in the disc (a blob tracked onto
// the board, docs/rendered.md) spreads the weights over the disc (measured: 3.9 times a blob's
// spread), the disc clipped by the image's edge narrows them. Within kBlobSpreadTol of the
// spread of an isolated blob the detection is a blob; otherwise it fails.
constexpr double kBlobSpreadTol = 0.5;

// The spread of an isolated Gaussian blob of peak depth D and variance var (after the blur)
// with the weights max(0, depth - threshold) (blob_centroid): with u = r^2 / (2 var) the weight
// is D e^-u - t for u < u0 = ln(D / t), and the area element is proportional to du, so
// spread = 2 var int u w du / int w du
//        = 2 var (D (1 - e^-u0 (1 + u0)) - t u0^2 / 2) / (D (1 - e^-u0) - t u0)
// (t = 0: 2 var). The disc of blob_centroid (radius 4 sqrt(var), u <= 8) holds the weights
// whenever u0 <= 8, i.e. t >= D e^-8; below, the disc's cut is neglected (a relative 0.3%).
double blob_spread(double D, double t, double var) {
  if (!(t > 0)) return 2 * var;
  const double u0 = elementary::log(D / t);
  if (!(u0 > 0)) return 0;
  const double e = elementary::exp(-u0);
  return 2 * var * (D * (1 - e * (1 + u0)) - t * u0 * u0 / 2) / (D * (1 - e) - t * u0);
}

// Tracking jumps (docs/rendered.md): cornerSubPix seeded by the last frame's detections can
// converge on a neighbouring corner when the board moves fast. Two checks of the detections
// against the board's homography G fitted to them (the board's points to the detections,
// homography_dlt_n) reject such a board:
// - one corner (or a few) on a neighbour: it is about a corner spacing off G, where the
//   detector's own error (0.1 px) and a lens's departure from a homography are far below
//   kJumpResidual times the smallest spacing of neighbouring corners;
// - the whole board off by more than a quarter of a square (G fits): shifted by k spacings (an
//   odd k swaps dark and light around the corners; an even one puts the outer corners on the
//   board's edge against the paper), or left where the last frame had it (seeds farther from
//   the corners than cornerSubPix's window: it stays put); board_pattern_seen.
constexpr double kJumpResidual = 0.25;

// The homography fitted to the detections p of the board's points x, and the largest distance
// of a p_i to G x_i (infinite when not finite).
double board_fit(const PixelSet& x, const PixelSet& p, Matrix3d& G) {
  G = homography_dlt_n(x, p).G;
  double worst = 0;
  for (int i = 0; i < x.size(); ++i) {
    const Vector3d h = G * x[i];
    const double d = (h.head<2>() / h.z() - p[i].head<2>()).norm();
    if (!(d <= worst)) worst = d;  // (a NaN too)
  }
  return std::isfinite(worst) ? worst : 1e300;
}

// Whether the board seen through G (board (x, y, 1) -> OpenCV's pixel coordinates) shows the
// board's pattern around every corner: the four points a quarter of a square diagonally from
// the corner that lie in the image have their squares' grey (below the mid-grey when dark).
// A board whose detections are off by more than a quarter of a square (shifted by whole
// spacings, or left where the last frame had it) fails.
bool board_pattern_seen(const cv::Mat_<unsigned char>& grey, const BoardGrid& g,
                        const Matrix3d& G) {
  constexpr double kMidGrey = (kDark + kLight) / 2;
  const double q = g.square / 4;
  for (int r = 0; r < g.ny; ++r)
    for (int c = 0; c < g.nx; ++c)
      for (int k = 0; k < 4; ++k) {
        const double x = g.x0 + c * g.square + (k & 1 ? q : -q);
        const double y = g.y0 + r * g.square + (k & 2 ? q : -q);
        const Vector3d h = G * Vector3d(x, y, 1);
        const double u = h.x() / h.z(), v = h.y() / h.z();
        if (!std::isfinite(u) || !std::isfinite(v)) return false;
        const long i = std::lround(u), j = std::lround(v);
        if (i < 0 || j < 0 || i >= grey.cols || j >= grey.rows) continue;
        const bool dark = grey_of(board_square(g, x, y), g) == kDark;
        if ((grey(static_cast<int>(j), static_cast<int>(i)) < kMidGrey) != dark) return false;
      }
  return true;
}

// Sub-pixel intensity centroid of a dark blob near seed (mean shift over a disc of radius r):
// false when the disc leaves the image or holds no blob; spread: the weights' spread about c.
bool blob_centroid(const cv::Mat_<unsigned char>& grey, double r, double threshold,
                   Eigen::Vector2d& c, double& spread) {
  for (int it = 0; it < 10; ++it) {
    // (the disc clipped to the image: a blob at the edge is found, pulled inwards)
    if (!(c.x() >= -kHalf && c.y() >= -kHalf && c.x() <= grey.cols - kHalf &&
          c.y() <= grey.rows - kHalf))
      return false;
    const int x0 = std::max(0, static_cast<int>(std::floor(c.x() - r)));
    const int x1 = std::min(grey.cols - 1, static_cast<int>(std::ceil(c.x() + r)));
    const int y0 = std::max(0, static_cast<int>(std::floor(c.y() - r)));
    const int y1 = std::min(grey.rows - 1, static_cast<int>(std::ceil(c.y() + r)));
    double sw = 0, sx = 0, sy = 0, sr2 = 0;
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) {
        const double dx = x - c.x(), dy = y - c.y();
        if (dx * dx + dy * dy > r * r) continue;
        const double w = std::max(0.0, kLight - grey(y, x) - threshold);
        sw += w;
        sx += w * x;
        sy += w * y;
        sr2 += w * (dx * dx + dy * dy);
      }
    if (!(sw > 0.1 * kBlobDepth)) return false;
    const Eigen::Vector2d next(sx / sw, sy / sw);
    spread = sr2 / sw - (next - c).squaredNorm();  // about the new centroid
    const double moved = (next - c).norm();
    c = next;
    if (moved < 1e-3) break;
  }
  return true;
}

// Draw the scene at the pose (R, x_f) into out (grey levels, before the blur and the sensor):
// the board, and the blobs at the (distorted) pixels p_v.
void draw_scene(Buffers& b, const LoopSetup& L, const BoardGrid& g, bool zero_lens,
                const Matrix3d& R, const Vector3d& x_f, const PixelSet& p_v, cv::Mat_<float>& out) {
  const RenderOptions& ro = L.options.render;
  const int W = static_cast<int>(L.width), H = static_cast<int>(L.height);
  const int m = p_v.size();
  // The board plane at the true pose: board (x, y, 1) -> pinhole pixel by G = A [r1 r2 t].
  const Matrix3d Rb = R * L.desired.R;
  const Vector3d tb = R * L.desired.t + x_f;
  Matrix3d G;
  G << Rb.col(0), Rb.col(1), tb;
  G = L.A * G;
  const Matrix3d Ginv = G.inverse();

  // Render the board: the code of the square at every pixel corner; a pixel whose four corners
  // see one square is that square's grey, the others are sampled (kSamples).
  out.create(H, W);
  b.code.resize(static_cast<std::size_t>((W + 1) * (H + 1)));
  for (int j = 0; j <= H; ++j)
    for (int i = 0; i <= W; ++i)
      b.code[static_cast<std::size_t>(j * (W + 1) + i)] =
          square_at(Ginv, g, to_pinhole(b.lens, zero_lens, i - 0.5, j - 0.5));
  for (int j = 0; j < H; ++j) {
    const int* c0 = &b.code[static_cast<std::size_t>(j * (W + 1))];
    const int* c1 = c0 + (W + 1);
    float* row = out[j];
    for (int i = 0; i < W; ++i) {
      if (c0[i] == c0[i + 1] && c0[i] == c1[i] && c0[i] == c1[i + 1]) {
        row[i] = static_cast<float>(grey_of(c0[i], g));
        continue;
      }
      double sum = 0;
      for (int k = 0; k < kSamples; ++k) {
        const double x = i - 0.5 + (k + 0.5) / kSamples;
        const double y = j - 0.5 + ((k * kRooksStep) % kSamples + 0.5) / kSamples;
        sum += grey_of(square_at(Ginv, g, to_pinhole(b.lens, zero_lens, x, y)), g);
      }
      row[i] = static_cast<float>(sum / kSamples);
    }
  }
  // The distant features: dark Gaussian blobs at their (distorted) pixels.
  const double sb = ro.blob_sigma_px, rb = 4 * sb;
  for (int k = 0; k < m; ++k) {
    const double cx = p_v[k].x() - kHalf, cy = p_v[k].y() - kHalf;
    if (!std::isfinite(cx) || !std::isfinite(cy)) continue;
    const int x0 = std::max(0, static_cast<int>(std::floor(cx - rb)));
    const int x1 = std::min(W - 1, static_cast<int>(std::ceil(cx + rb)));
    const int y0 = std::max(0, static_cast<int>(std::floor(cy - rb)));
    const int y1 = std::min(H - 1, static_cast<int>(std::ceil(cy + rb)));
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) {
        const double r2 = (x - cx) * (x - cx) + (y - cy) * (y - cy);
        out(y, x) -= static_cast<float>(kBlobDepth * elementary::exp(-r2 / (2 * sb * sb)));
      }
  }
}

// Render frame `frame` at the state s into buffers.grey (p, p_v: the true distorted pixels at
// s): the scene, averaged over the exposure's sub-frames with motion blur (exposure_subframes),
// then defocus, noise and 8-bit grey levels.
void render(const LoopSetup& L, const LoopState& s, std::uint64_t frame, const BoardGrid& g,
            const PixelSet& p, const PixelSet& p_v) {
  static std::once_flag serial;
  std::call_once(serial, [] { cv::setNumThreads(0); });  // the sweep's threads are the threads
  const RenderOptions& ro = L.options.render;
  const int W = static_cast<int>(L.width), H = static_cast<int>(L.height);
  Buffers& b = buffers;
  const Lens& lens = L.effects.lens;
  const bool zero_lens = lens.zero();
  if (!zero_lens && !b.lens.same(L.A, lens, W, H)) {
    b.lens.A = L.A;
    b.lens.lens = lens;
    b.lens.W = W;
    b.lens.H = H;
    b.lens.node.resize(static_cast<std::size_t>((W + 1) * (H + 1)));
    for (int j = 0; j <= H; ++j)
      for (int i = 0; i <= W; ++i)
        b.lens.node[static_cast<std::size_t>(j * (W + 1) + i)] =
            undistort_pixel(L.A, lens, Vector3d(i, j, 1.0)).head<2>();
  }
  const int N = exposure_subframes(L, s, p, p_v);
  if (N == 0) {  // (no motion blur)
    draw_scene(b, L, g, zero_lens, s.R, s.x_f, p_v, b.img);
  } else {
    // Motion blur: the mean of N sub-frames at the midpoints of the exposure's N parts.
    b.img.create(H, W);
    b.img.setTo(0);
    PixelSet p_j, p_v_j;
    for (int j = 0; j < N; ++j) {
      const RelativePose pose = exposure_pose(L, s, ro.exposure_s * (j + 0.5) / N);
      true_pixels(L, pose, p_j, p_v_j);
      draw_scene(b, L, g, zero_lens, pose.R, pose.x_f, p_v_j, b.sub);
      b.img += b.sub;
    }
    b.img *= 1.0 / N;
  }
  // Defocus, then the sensor: noise (counter-based: frame and pixel), 8-bit grey levels.
  if (ro.blur_px > 0)
    cv::GaussianBlur(b.img, b.img, cv::Size(0, 0), ro.blur_px, ro.blur_px, cv::BORDER_REPLICATE);
  b.grey.create(H, W);
  const std::uint64_t px = static_cast<std::uint64_t>(W) * static_cast<std::uint64_t>(H);
  const std::uint64_t draws = (px + 3) / 4;
  for (std::uint64_t q = 0; q < draws; ++q) {
    double noise[4] = {0, 0, 0, 0};
    if (ro.sensor_noise > 0) {
      // Four pixels a draw: each the sum of four 13-bit uniforms of the draw's four 53-bit
      // ones (Irwin-Hall, 4 terms), centred and scaled to unit variance.
      const auto u = uniform4(L.noise.seed, L.noise.trial, Stream::kRenderNoise, frame * draws + q);
      std::uint64_t bits[4];
      for (int k = 0; k < 4; ++k) bits[k] = static_cast<std::uint64_t>(u[k] * 9007199254740992.0);
      for (int k = 0; k < 4; ++k) {
        double sum = 0;
        for (int t = 0; t < 4; ++t)
          sum += (static_cast<double>((bits[t] >> (13 * k)) & 8191) + 0.5) / 8192;
        noise[k] = (sum - 2) * 1.7320508075688772 * ro.sensor_noise;
      }
    }
    for (int k = 0; k < 4; ++k) {
      const std::uint64_t idx = 4 * q + static_cast<std::uint64_t>(k);
      if (idx >= px) break;
      const int x = static_cast<int>(idx % static_cast<std::uint64_t>(W));
      const int y = static_cast<int>(idx / static_cast<std::uint64_t>(W));
      const double v = std::nearbyint(b.img(y, x) + noise[k]);
      b.grey(y, x) = static_cast<unsigned char>(std::clamp(v, 0.0, 255.0));
    }
  }
}

}  // namespace

std::vector<unsigned char> render_image(const LoopSetup& L, const LoopState& s,
                                        std::uint64_t frame) {
  BoardGrid g;
  board_grid(L.O, g);
  PixelSet p, p_v;
  true_pixels(L, RelativePose{s.R, s.x_f}, p, p_v);
  render(L, s, frame, g, p, p_v);
  const cv::Mat_<unsigned char>& grey = buffers.grey;
  return std::vector<unsigned char>(grey.begin(), grey.end());
}

const char* last_detection_failure() { return failure; }

bool render_and_detect(const LoopSetup& L, LoopState& s, std::uint64_t frame, PixelSet& p,
                       PixelSet& p_v) {
  const RenderOptions& ro = L.options.render;
  const int W = static_cast<int>(L.width), H = static_cast<int>(L.height);
  const int n = p.size(), m = p_v.size();
  BoardGrid g;
  board_grid(L.O, g);  // (the loader has checked that the points are a board)
  Buffers& b = buffers;
  render(L, s, frame, g, p, p_v);
  const auto failed = [](const char* why) {
    failure = why;
    return false;
  };

  // The corners: cornerSubPix from the last frame's detections; from findChessboardCornersSB
  // at the first frame and when tracking fails. The nearest of the board's symmetric orderings
  // to the last detections (the true pixels at the first frame) names the corners.
  const bool have_last = s.detected_p.size() == n;
  PixelSet board_xy(n);
  for (int i = 0; i < n; ++i) board_xy[i] = Vector3d(L.O[i].x(), L.O[i].y(), 1.0);
  std::vector<cv::Point2f> pts(static_cast<std::size_t>(n));
  const auto refine = [&](std::vector<cv::Point2f>& c) {
    // The window: a third of the smallest spacing of neighbouring corners (2..10 px).
    double d_min = 1e300;
    for (int i = 0; i < n; ++i)
      for (int k = 0; k < n; ++k)
        if (std::abs(g.col[i] - g.col[k]) + std::abs(g.row[i] - g.row[k]) == 1) {
          const cv::Point2f d = c[static_cast<std::size_t>(i)] - c[static_cast<std::size_t>(k)];
          d_min = std::min(d_min, static_cast<double>(std::hypot(d.x, d.y)));
        }
    if (!(d_min >= 6)) return failed("neighbouring corners closer than 6 px");
    // (and no wider than the nearest corner's distance to the border allows: >= 2 px)
    double border = 1e300;
    for (const auto& q : c)
      border = std::min({border, static_cast<double>(q.x), static_cast<double>(q.y), W - 1.0 - q.x,
                         H - 1.0 - q.y});
    const int w = std::min(std::clamp(static_cast<int>(d_min / 3), 2, 10),
                           static_cast<int>(std::floor(border)) - 1);
    if (w < 2) return failed("a corner within 3 px of the image's edge");
    const auto inside = [&](const cv::Point2f& q) {
      return q.x >= w + 1 && q.y >= w + 1 && q.x <= W - w - 2 && q.y <= H - w - 2;
    };
    const std::vector<cv::Point2f> seed = c;
    cv::cornerSubPix(b.grey, c, cv::Size(w, w), cv::Size(-1, -1),
                     cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 40, 1e-3));
    for (std::size_t i = 0; i < c.size(); ++i) {
      const cv::Point2f d = c[i] - seed[i];
      if (!inside(c[i]) || !(std::hypot(d.x, d.y) < w) || !std::isfinite(c[i].x))
        return failed("a corner moved beyond its window or to the image's edge");
    }
    // A tracking jump: a corner converged on a neighbour is off the board's homography (the
    // board's points to the detections, homography_dlt_n) by about a corner spacing.
    PixelSet found_px(n);
    for (int i = 0; i < n; ++i)
      found_px[i] = Vector3d(c[static_cast<std::size_t>(i)].x, c[static_cast<std::size_t>(i)].y, 1);
    Matrix3d G;
    if (!(board_fit(board_xy, found_px, G) <= kJumpResidual * d_min))
      return failed("a corner off the board's homography");
    return board_pattern_seen(b.grey, g, G) || failed("the board's pattern not where it is seen");
  };
  bool found = false;
  if (s.tracking) {
    for (int i = 0; i < n; ++i)
      pts[static_cast<std::size_t>(i)] =
          cv::Point2f(static_cast<float>(s.detected_p[i].x() - kHalf),
                      static_cast<float>(s.detected_p[i].y() - kHalf));
    found = refine(pts);
  }
  if (!found) {
    std::vector<cv::Point2f> sb_pts;
    if (cv::findChessboardCornersSB(b.grey, cv::Size(g.nx, g.ny), sb_pts, 0) &&
        static_cast<int>(sb_pts.size()) == n) {
      double best = 1e300;
      const int n_orders = g.nx == g.ny ? 8 : 4;
      for (int o = 0; o < n_orders; ++o) {
        std::vector<cv::Point2f> c(static_cast<std::size_t>(n));
        double d2 = 0;
        for (int i = 0; i < n; ++i) {
          int cc = g.col[i], rr = g.row[i];
          if (o & 1) cc = g.nx - 1 - cc;
          if (o & 2) rr = g.ny - 1 - rr;
          if (o & 4) std::swap(cc, rr);
          c[static_cast<std::size_t>(i)] = sb_pts[static_cast<std::size_t>(rr * g.nx + cc)];
          const Vector3d& ref = have_last ? s.detected_p[i] : p[i];
          d2 += std::pow(c[static_cast<std::size_t>(i)].x + kHalf - ref.x(), 2) +
                std::pow(c[static_cast<std::size_t>(i)].y + kHalf - ref.y(), 2);
        }
        if (d2 < best) {
          best = d2;
          pts = c;
        }
      }
      found = refine(pts);
    } else {
      failed("findChessboardCornersSB found no board");
    }
  }
  // The blobs: intensity centroids from the last detections (the true pixels when the tracker
  // starts: its initialisation, as a click starts a dot tracker).
  PixelSet blobs(m);
  const double sb = ro.blob_sigma_px;
  const double r_blob = 4 * std::sqrt(sb * sb + ro.blur_px * ro.blur_px);
  const double spread_blob = blob_spread(kBlobDepth * sb * sb / (sb * sb + ro.blur_px * ro.blur_px),
                                         3 * ro.sensor_noise, sb * sb + ro.blur_px * ro.blur_px);
  for (int k = 0; k < m && found; ++k) {
    Eigen::Vector2d c = (s.tracking && s.detected_p_v.size() == m ? s.detected_p_v[k].head<2>()
                                                                  : p_v[k].head<2>()) -
                        Eigen::Vector2d(kHalf, kHalf);
    double spread = 0;
    found = std::isfinite(c.x()) && std::isfinite(c.y()) &&
            blob_centroid(b.grey, r_blob, 3 * ro.sensor_noise, c, spread);
    if (!found) failed("a blob out of the image or too faint");
    found = found && (std::abs(spread / spread_blob - 1) <= kBlobSpreadTol ||
                      failed("a blob's spread is no isolated blob's (on or by the board)"));
    blobs[k] = Vector3d(c.x() + kHalf, c.y() + kHalf, 1.0);
  }
  s.tracking = found;
  if (!found) return false;
  failure = "";
  s.detected_p.resize(n);
  for (int i = 0; i < n; ++i) {
    const cv::Point2f& q = pts[static_cast<std::size_t>(i)];
    p[i] = Vector3d(q.x + kHalf, q.y + kHalf, 1.0);
    s.detected_p[i] = p[i];
  }
  p_v = blobs;
  s.detected_p_v = blobs;
  return true;
}

}  // namespace vsrobust::detail
