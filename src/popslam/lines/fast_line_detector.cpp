#include "popslam/lines/fast_line_detector.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "popslam/core/error.h"

namespace popslam {

namespace {

// Total-least-squares line of a run of chain pixels, kept as a normalised
// homogeneous line a x + b y + c = 0. The fit rounds its angle and centroid
// to float as cv::fitLine does: a pixel's distance from the line is compared
// with the tolerance, and without the same rounding a pixel right at the
// tolerance would be judged differently from ximgproc's FLD now and then
// (0.1 % of the segments on ICL kt3 in double precision), enough to move a
// chaotic SLAM run (docs/lines.md).
struct LineFit {
  double sx = 0, sy = 0, sxx = 0, syy = 0, sxy = 0;  // exact: integer sums
  int n = 0;
  double a = 0, b = 1, c = 0;

  void reset() { *this = {}; }
  void add(const cv::Point& p) {
    sx += p.x;
    sy += p.y;
    sxx += double(p.x) * p.x;
    syy += double(p.y) * p.y;
    sxy += double(p.x) * p.y;
    ++n;
  }
  void solve() {
    const double x = sx / n, y = sy / n;
    const double dxx = sxx / n - x * x, dyy = syy / n - y * y, dxy = sxy / n - x * y;
    const float t = static_cast<float>(std::atan2(2 * dxy, dxx - dyy)) / 2;  // principal axis
    const float px = static_cast<float>(x), py = static_cast<float>(y);
    through(px, py, px + std::cos(t), py + std::sin(t));
  }
  void through(double x1, double y1, double x2, double y2) {
    a = y1 - y2;
    b = x2 - x1;
    c = x1 * y2 - y1 * x2;
    const double w = std::sqrt(a * a + b * b);
    a /= w;
    b /= w;
    c /= w;
  }
  double distance(const cv::Point& p) const { return std::abs(a * p.x + b * p.y + c); }
  Eigen::Vector2d project(double x, double y) const {
    const double d = a * x + b * y + c;
    return {x - d * a, y - d * b};
  }
};

// FLD's filter, on the float endpoints it outputs: at least L long, and not
// with both ends within 5 px of the same image border.
bool kept(const Eigen::Vector2d& a, const Eigen::Vector2d& b, int L, int w, int h) {
  const float x1 = static_cast<float>(a.x()), y1 = static_cast<float>(a.y());
  const float x2 = static_cast<float>(b.x()), y2 = static_cast<float>(b.y());
  if (std::sqrt((x1 - x2) * (x1 - x2) + (y1 - y2) * (y1 - y2)) < static_cast<float>(L)) return false;
  const float fw = static_cast<float>(w), fh = static_cast<float>(h);
  return !((x1 <= 5.0f && x2 <= 5.0f) || (y1 <= 5.0f && y2 <= 5.0f) || (x1 >= fw - 5.0f && x2 >= fw - 5.0f) ||
           (y1 >= fh - 5.0f && y2 >= fh - 5.0f));
}

// FLD's orientation: p0 -> p1 keeps the brighter side on the left (image
// axes, y down), judged by the grey values one pixel either side at ten
// points along the segment. Something downstream depends on it (ICL's SLAM
// runs moved without it, docs/lines.md). Reproduced with
// ximgproc's arithmetic (float, cv::fastAtan2, points kept 5 px inside the
// image) for the same segments.
LineSegment oriented(const cv::Mat& gray, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const float x0 = static_cast<float>(a.x()), y0 = static_cast<float>(a.y());
  const float x1 = static_cast<float>(b.x()), y1 = static_cast<float>(b.y());
  const double ang = static_cast<double>(static_cast<float>(cv::fastAtan2(y1 - y0, x1 - x0) / 180.0f * CV_PI));
  const double dx = static_cast<double>(x1) - x0, dy = static_cast<double>(y1) - y0;
  const double nx = std::cos(90.0 * CV_PI / 180.0 + ang), ny = std::sin(90.0 * CV_PI / 180.0 + ang);
  const auto inside = [](int v, int size) { return v <= 5 ? 5 : v >= size - 5 ? size - 5 : v; };
  constexpr int kPoints = 10;
  int right = 0, left = 0;
  for (int i = 0; i < kPoints; ++i) {
    float px = x0, py = y0;
    if (i == kPoints - 1) {
      px = x1;
      py = y1;
    } else if (i > 0) {
      px = x0 + static_cast<float>(dx) / float(kPoints - 1) * static_cast<float>(i);
      py = y0 + static_cast<float>(dy) / float(kPoints - 1) * static_cast<float>(i);
    }
    right += gray.at<uchar>(inside(cvRound(py + ny), gray.rows), inside(cvRound(px + nx), gray.cols));
    left += gray.at<uchar>(inside(cvRound(py - ny), gray.rows), inside(cvRound(px - nx), gray.cols));
  }
  const Eigen::Vector2d p0(x0, y0), p1(x1, y1);
  return right > left ? LineSegment{p1, p0} : LineSegment{p0, p1};
}

}  // namespace

LineSegments detect_fast_lines(const cv::Mat& gray, const FastLineParams& p) {
  LineSegments out;
  if (gray.empty() || gray.rows < 3 || gray.cols < 3) return out;
  if (gray.type() != CV_8UC1) throw Error("detect_fast_lines: expected an 8-bit single-channel image");
  cv::Mat canny, edges;
  cv::Canny(gray, canny, p.canny_low, p.canny_high, p.canny_aperture);
  // ximgproc's FLD clears these two corners; so does this, so that both
  // give the same segments.
  canny(cv::Rect(0, 0, std::min(6, canny.cols), std::min(6, canny.rows))).setTo(0);
  canny(cv::Rect(std::max(0, canny.cols - 5), std::max(0, canny.rows - 5), std::min(5, canny.cols),
               std::min(5, canny.rows)))
      .setTo(0);
  // A one-pixel zero frame around the edge map lets the walk skip bounds
  // checks (its index is into the framed map; the chain keeps image
  // coordinates).
  cv::copyMakeBorder(canny, edges, 1, 1, 1, 1, cv::BORDER_CONSTANT, 0);

  const int w = edges.cols, h = edges.rows;
  const int step = static_cast<int>(edges.step);
  uchar* e = edges.data;
  // The 8 neighbours, each with a direction code: codes of adjacent
  // directions differ by 1 (modulo 8), so the walk can average them.
  struct Neighbour {
    int dx, dy, code;
  };
  static constexpr Neighbour kNb[8] = {{1, 1, 0},  {0, 1, 1},   {-1, 1, 2},  {-1, 0, 3},
                                       {-1, -1, 4}, {0, -1, -3}, {1, -1, -2}, {1, 0, -1}};
  int off[8];
  for (int k = 0; k < 8; ++k) off[k] = kNb[k].dy * step + kNb[k].dx;

  std::vector<cv::Point> chain;  // image coordinates
  const int L = std::max(2, p.min_length);
  // Compared as ximgproc does, with the tolerance in float.
  const double tol = static_cast<float>(p.tolerance_px);
  const double max_x = gray.cols - 1.0, max_y = gray.rows - 1.0;
  const auto clamped = [&](const Eigen::Vector2d& q) {  // into the image, as ximgproc's endpoints
    return Eigen::Vector2d(std::clamp(q.x(), 0.0, max_x), std::clamp(q.y(), 0.0, max_y));
  };
  LineFit fit;

  for (int y = 1; y < h - 1; ++y) {
    for (int x = 1; x < w - 1; ++x) {
      if (!e[y * step + x]) continue;
      // Walk from the seed, one way: each step goes to the edge neighbour
      // closest to the mean heading so far (float, as FLD, for the same
      // ties), and a turn of 90 degrees or more from it ends the chain.
      chain.clear();
      int at = y * step + x, ax = x - 1, ay = y - 1;
      e[at] = 0;
      chain.emplace_back(ax, ay);
      float heading = 0;
      for (int n = 0;; ++n) {
        int best = -1;
        float best_turn = 7;
        for (int k = 0; k < 8; ++k) {
          if (!e[at + off[k]]) continue;
          if (n == 0) {
            best = k;
            best_turn = 0;
            break;
          }
          float turn = std::abs(static_cast<float>(kNb[k].code) - heading);
          if (turn > 4) turn = 8 - turn;
          if (turn <= best_turn) {  // ties: the later neighbour
            best_turn = turn;
            best = k;
          }
        }
        if (best < 0 || best_turn >= 2) break;
        heading = n == 0 ? static_cast<float>(kNb[best].code)
                         : (heading * static_cast<float>(n) + static_cast<float>(kNb[best].code)) /
                               static_cast<float>(n + 1);
        at += off[best];
        ax += kNb[best].dx;
        ay += kNb[best].dy;
        e[at] = 0;
        chain.emplace_back(ax, ay);
      }
      const int total = static_cast<int>(chain.size());
      if (total < L + 1) continue;

      // Cut the chain into straight runs: a run starts where L + 1
      // consecutive pixels lie within tol of the line through the first and
      // last, and grows while each next pixel lies within tol of the run's
      // line (refitted to the whole run before giving up on a pixel).
      for (int i = 0; i + L < total; ++i) {
        fit.through(chain[i].x, chain[i].y, chain[i + L].x, chain[i + L].y);
        bool straight = true;
        for (int k = i + 1; k < i + L && straight; ++k) straight = fit.distance(chain[k]) <= tol;
        if (!straight) continue;
        fit.reset();
        for (int k = i; k <= i + L; ++k) fit.add(chain[k]);
        fit.solve();
        // The run's start: its first pixel moved onto this first line and
        // rounded to a pixel (FLD's rule).
        const Eigen::Vector2d s0 = clamped(fit.project(chain[i].x, chain[i].y));
        const double sx0 = cvRound(static_cast<float>(s0.x())), sy0 = cvRound(static_cast<float>(s0.y()));
        int last = i + L;
        for (int k = i + L + 1; k < total; ++k) {
          if (fit.distance(chain[k]) > tol) {
            fit.solve();  // the line of the whole run so far (the sums are current)
            if (fit.distance(chain[k]) > tol) break;
          }
          fit.add(chain[k]);
          last = k;
        }
        fit.solve();
        const Eigen::Vector2d a = clamped(fit.project(sx0, sy0));
        const Eigen::Vector2d b = clamped(fit.project(chain[last].x, chain[last].y));
        if (kept(a, b, L, gray.cols, gray.rows)) out.push_back(oriented(gray, a, b));
        i = last;  // with the loop's ++i: the next run starts after this one
      }
    }
  }
  return out;
}

}  // namespace popslam
