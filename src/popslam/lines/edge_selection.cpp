#include "popslam/core/option_checks.h"
#include "popslam/lines/edge_selection.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <opencv2/imgproc.hpp>

#include "popslam/core/error.h"

namespace popslam {

void EdgeSelectionOptions::check() const {
  if (!(vertical_vp_deg >= 0 && vertical_vp_deg < 90)) throw Error("edge selection: vertical_vp_deg must be in [0, 90)");
  require_each("edge selection",
               {{"vertical_deg", vertical_deg},
                {"min_length", min_length},
                {"close_px", close_px},
                {"overlap_px", overlap_px},
                {"pre_merge_dist", pre_merge_dist},
                {"pre_merge_angle_deg", pre_merge_angle_deg},
                {"curve_border_px", curve_border_px},
                {"post_short", post_short},
                {"bind_px", bind_px},
                {"merge_dist", merge_dist},
                {"merge_angle_deg", merge_angle_deg},
                {"extend_px", extend_px},
                {"non_ground_above_px", non_ground_above_px}},
               [](double x) { return x >= 0 && std::isfinite(x); }, "finite and >= 0");
  if (vertical_deg >= 90) throw Error("edge selection: vertical_deg must be < 90");
  if (closing_kernel < 0 || closing_kernel > 201) throw Error("edge selection: closing_kernel must be in [0, 201]");
  if (!(min_hole_fraction >= 0)) throw Error("edge selection: min_hole_fraction must be >= 0");
  if (!(ground_below_px >= 0) || ground_run_px < 1 || !(ground_below_fraction >= 0 && ground_below_fraction <= 1))
    throw Error("edge selection: ground_below_px >= 0, ground_run_px >= 1, ground_below_fraction in [0, 1]");
}

// ---------------------------------------------------------------- F and O ---

double horizontal_overlap(const LineSegment& a, const LineSegment& b) {
  return std::max(0.0, std::min(a.u_max(), b.u_max()) - std::max(a.u_min(), b.u_min()));
}

namespace {

using Interval = std::pair<double, double>;

// Sorted disjoint union of intervals.
std::vector<Interval> interval_union(std::vector<Interval> iv) {
  std::sort(iv.begin(), iv.end());
  std::vector<Interval> out;
  for (const Interval& i : iv) {
    if (!out.empty() && i.first <= out.back().second)
      out.back().second = std::max(out.back().second, i.second);
    else
      out.push_back(i);
  }
  return out;
}

// Length of [a, b] already covered by the disjoint union u.
double covered(const std::vector<Interval>& u, double a, double b) {
  double c = 0;
  for (const Interval& i : u) c += std::max(0.0, std::min(b, i.second) - std::max(a, i.first));
  return c;
}

}  // namespace

double horizontal_coverage(const LineSegments& edges) {
  std::vector<Interval> iv;
  for (const LineSegment& e : edges) iv.emplace_back(e.u_min(), e.u_max());
  double c = 0;
  for (const Interval& i : interval_union(iv)) c += i.second - i.first;
  return c;
}

double marginal_gain(const LineSegment& e, const LineSegments& S) {
  std::vector<Interval> iv;
  for (const LineSegment& s : S) iv.emplace_back(s.u_min(), s.u_max());
  const auto u = interval_union(iv);
  return (e.u_max() - e.u_min()) - covered(u, e.u_min(), e.u_max());
}

std::vector<int> greedy_select(const LineSegments& cand, double overlap_px) {
  const int n = static_cast<int>(cand.size());
  std::vector<int> chosen;
  std::vector<char> used(n, 0), infeasible(n, 0);
  std::vector<Interval> u;  // union of chosen intervals
  for (;;) {
    int best = -1;
    double best_gain = 0, best_len = 0;
    for (int i = 0; i < n; ++i) {
      if (used[i] || infeasible[i]) continue;
      const double gain = (cand[i].u_max() - cand[i].u_min()) - covered(u, cand[i].u_min(), cand[i].u_max());
      const double len = cand[i].length();
      // Strictly positive gain: an edge adding no coverage cannot improve F.
      if (gain > 1e-9 && (best < 0 || gain > best_gain + 1e-9 ||
                          (std::abs(gain - best_gain) <= 1e-9 && len > best_len))) {
        best = i;
        best_gain = gain;
        best_len = len;
      }
    }
    if (best < 0) break;
    used[best] = 1;
    chosen.push_back(best);
    u.emplace_back(cand[best].u_min(), cand[best].u_max());
    u = interval_union(u);
    // I_ovlp: an edge conflicting with the new one can never be added.
    for (int i = 0; i < n; ++i)
      if (!used[i] && !infeasible[i] && horizontal_overlap(cand[i], cand[best]) >= overlap_px)
        infeasible[i] = 1;
  }
  return chosen;
}

// ------------------------------------------------------------------- xi ----

std::vector<Eigen::Vector2d> ground_boundary_curve(const cv::Mat& ground_mask, int closing_kernel,
                                                   double border_px, double min_hole_fraction) {
  std::vector<Eigen::Vector2d> out;
  if (ground_mask.empty() || ground_mask.type() != CV_8UC1) return out;
  cv::Mat bin;
  cv::threshold(ground_mask, bin, 127, 255, cv::THRESH_BINARY);
  if (closing_kernel > 1) {
    const cv::Mat k = cv::getStructuringElement(cv::MORPH_RECT, {closing_kernel, closing_kernel});
    // Border value 0 outside for the dilation, 255 for the erosion would bias;
    // replicate keeps regions touching the border touching it.
    cv::morphologyEx(bin, bin, cv::MORPH_CLOSE, k, {-1, -1}, 1, cv::BORDER_REPLICATE);
  }
  std::vector<std::vector<cv::Point>> contours;
  std::vector<cv::Vec4i> hierarchy;  // CCOMP: outer contours and their holes
  cv::findContours(bin, contours, hierarchy, cv::RETR_CCOMP, cv::CHAIN_APPROX_NONE);
  if (contours.empty()) return out;
  int best = -1;
  double best_area = -1;
  for (int i = 0; i < static_cast<int>(contours.size()); ++i) {
    if (hierarchy[static_cast<size_t>(i)][3] >= 0) continue;  // a hole
    const double a = cv::contourArea(contours[static_cast<size_t>(i)]);
    if (a > best_area) best_area = a, best = i;
  }
  if (best < 0) return out;
  const double w = ground_mask.cols, h = ground_mask.rows;
  auto add = [&](const std::vector<cv::Point>& c) {
    for (const cv::Point& p : c) {
      if (p.x < border_px || p.y < border_px || p.x > w - 1 - border_px || p.y > h - 1 - border_px) continue;
      out.emplace_back(p.x, p.y);
    }
  };
  add(contours[static_cast<size_t>(best)]);
  // Holes of the region, in hierarchy order (deterministic).
  for (int c = hierarchy[static_cast<size_t>(best)][2]; c >= 0; c = hierarchy[static_cast<size_t>(c)][0])
    if (cv::contourArea(contours[static_cast<size_t>(c)]) >= min_hole_fraction * w * h) add(contours[static_cast<size_t>(c)]);
  return out;
}

cv::Rect boundary_roi(const std::vector<Eigen::Vector2d>& xi, cv::Size image, double margin) {
  if (xi.empty()) return {};
  double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
  for (const auto& p : xi) x0 = std::min(x0, p.x()), y0 = std::min(y0, p.y()), x1 = std::max(x1, p.x()), y1 = std::max(y1, p.y());
  const cv::Rect r(cv::Point(static_cast<int>(std::floor(x0 - margin)), static_cast<int>(std::floor(y0 - margin))),
                   cv::Point(static_cast<int>(std::ceil(x1 + margin)) + 1, static_cast<int>(std::ceil(y1 + margin)) + 1));
  return r & cv::Rect(0, 0, image.width, image.height);
}

double angle_to_vanishing_point(const LineSegment& s, const Eigen::Vector3d& vp) {
  const Eigen::Vector2d d = s.p1 - s.p0, m = 0.5 * (s.p0 + s.p1);
  // Direction from the midpoint to vp (a direction itself when vp is at infinity).
  const Eigen::Vector2d t = vp.head<2>() - m * vp.z();
  const double dn = d.norm(), tn = t.norm();
  if (!(dn > 0) || !(tn > 0)) return 0.0;
  const double c = std::min(1.0, std::abs(d.dot(t)) / (dn * tn));
  return std::acos(c) * 180.0 / M_PI;
}

namespace {

// Point set with a uniform bucket grid: "is p within r of the curve" for
// r <= cell in O(points in 3x3 cells), usually far less (early exit).
class CurveIndex {
 public:
  CurveIndex(const std::vector<Eigen::Vector2d>& pts, int w, int h, double cell)
      : cell_(std::max(cell, 1.0)) {
    gw_ = static_cast<int>(std::ceil(w / cell_)) + 1;
    gh_ = static_cast<int>(std::ceil(h / cell_)) + 1;
    buckets_.assign(static_cast<size_t>(gw_) * gh_, {});
    for (const auto& p : pts) buckets_[idx(cx(p.x()), cy(p.y()))].push_back(p);
  }
  /// True when a curve point is closer than r to p (r <= cell: the 3x3
  /// cells around p hold every point within r). Stops at the first such
  /// point, nearest cell first.
  bool near(const Eigen::Vector2d& p, double r) const {
    const int x = cx(p.x()), y = cy(p.y());
    const double r2 = r * r;
    for (int k = 0; k < 9; ++k) {
      const int i = x + kOrder[k][0], j = y + kOrder[k][1];
      if (i < 0 || j < 0 || i >= gw_ || j >= gh_) continue;
      for (const auto& q : buckets_[idx(i, j)]) {
        const double d2 = (q - p).squaredNorm();
        // The result of sqrt(d2) < r, bit for bit; the square only decides
        // away from the rounding boundary.
        if (d2 < r2 * (1 - 1e-12) || (d2 <= r2 * (1 + 1e-12) && std::sqrt(d2) < r)) return true;
      }
    }
    return false;
  }
  /// dist(e, xi) < r of Eq. 2, dist being the max over 11 evenly spaced
  /// samples (t = 0, 0.1, ..., 1) of the distance to the nearest curve point:
  /// every sample must have a curve point closer than r (r <= cell).
  bool within(const LineSegment& s, double r) const {
    for (int k = 0; k <= 10; ++k)
      if (!near(s.p0 + (s.p1 - s.p0) * (k / 10.0), r)) return false;
    return true;
  }

 private:
  int cx(double x) const { return std::clamp(static_cast<int>(std::floor(x / cell_)), 0, gw_ - 1); }
  int cy(double y) const { return std::clamp(static_cast<int>(std::floor(y / cell_)), 0, gh_ - 1); }
  size_t idx(int i, int j) const { return static_cast<size_t>(j) * gw_ + i; }
  static constexpr int kOrder[9][2] = {{0, 0}, {-1, 0}, {1, 0}, {0, -1}, {0, 1}, {-1, -1}, {1, -1}, {-1, 1}, {1, 1}};
  double cell_;
  int gw_ = 0, gh_ = 0;
  std::vector<std::vector<Eigen::Vector2d>> buckets_;
};

double point_line_distance(const Eigen::Vector2d& p, const LineSegment& l) {
  const Eigen::Vector2d d = l.p1 - l.p0;
  const double n = d.norm();
  if (n <= 0) return (p - l.p0).norm();
  return std::abs(d.x() * (p.y() - l.p0.y()) - d.y() * (p.x() - l.p0.x())) / n;
}

// Point on the segment's infinite line at column x (segment not vertical).
Eigen::Vector2d at_x(const LineSegment& s, double x) {
  const double dx = s.p1.x() - s.p0.x();
  if (std::abs(dx) < 1e-12) return {x, s.p0.y()};
  const double t = (x - s.p0.x()) / dx;
  return s.p0 + t * (s.p1 - s.p0);
}

// Joins left-to-right pieces a then b when they are nearly collinear and the
// gap end(a)-start(b) is small.
// The cheap gap test goes first: most pairs are far apart, and the angle
// (two atan2) dominated the O(n^2) join loop. Same conjunction, same result.
bool joinable(const LineSegment& a, const LineSegment& b, double dist, double ang) {
  if ((b.p0 - a.p1).norm() >= dist) return false;
  if (angle_between_deg(a, b) >= ang) return false;
  return point_line_distance(b.p0, a) < dist && point_line_distance(b.p1, a) < dist;
}

void warn(EdgeSelectionDiagnostics& d, const std::string& msg) {
  spdlog::warn("select_ground_edges: {}", msg);
  d.warnings.push_back(msg);
}

// Where the ray from p along direction d leaves the image [0,w-1]x[0,h-1].
Eigen::Vector2d to_border(const Eigen::Vector2d& p, const Eigen::Vector2d& d, double w, double h) {
  double t = std::numeric_limits<double>::infinity();
  if (d.x() > 1e-12) t = std::min(t, (w - 1 - p.x()) / d.x());
  if (d.x() < -1e-12) t = std::min(t, -p.x() / d.x());
  if (d.y() > 1e-12) t = std::min(t, (h - 1 - p.y()) / d.y());
  if (d.y() < -1e-12) t = std::min(t, -p.y() / d.y());
  if (!std::isfinite(t) || t < 0) return p;
  return p + t * d;
}

}  // namespace

std::vector<char> ground_below_columns(const LineSegment& e, const cv::Mat& mask, double below_px, int run_px,
                                       int& u0) {
  const int W = mask.cols, H = mask.rows;
  u0 = std::max(0, static_cast<int>(std::ceil(e.u_min())));
  const int u1 = std::min(W - 1, static_cast<int>(std::floor(e.u_max())));
  std::vector<char> ok;
  if (u1 < u0 || std::abs(e.p1.x() - e.p0.x()) < 1e-9) return ok;
  ok.assign(static_cast<std::size_t>(u1 - u0 + 1), 0);
  for (int u = u0; u <= u1; ++u) {
    const double ve = e.row_at(u);
    const int v0 = std::max(0, static_cast<int>(std::floor(ve)));
    const int v1 = static_cast<int>(std::ceil(ve + below_px));
    char& c = ok[static_cast<std::size_t>(u - u0)];
    if (v0 + run_px > H - 1) {
      c = 1;
      continue;
    }
    int run = 0;
    for (int v = v0; v <= std::min(v1, H - 1); ++v) {
      run = mask.at<std::uint8_t>(v, u) ? run + 1 : 0;
      if (run >= run_px) break;
    }
    c = run >= run_px;
  }
  return ok;
}

bool ground_below_edge(const LineSegment& e, const cv::Mat& mask, double below_px, int run_px, double fraction) {
  int u0 = 0;
  const std::vector<char> ok = ground_below_columns(e, mask, below_px, run_px, u0);
  if (ok.empty()) return true;
  const auto good = std::count(ok.begin(), ok.end(), 1);
  return static_cast<double>(good) >= fraction * static_cast<double>(ok.size());
}

namespace {
// True when in at least half of the edge's columns (inside the image) the
// ground_run_px rows starting gap_px above the edge are mostly not ground.
bool non_ground_above_edge(const LineSegment& e, const cv::Mat& mask, double gap_px, int run_px) {
  const int u0 = std::max(0, static_cast<int>(std::ceil(e.u_min())));
  const int u1 = std::min(mask.cols - 1, static_cast<int>(std::floor(e.u_max())));
  if (u1 < u0 || !(e.p1.x() != e.p0.x())) return false;
  int n = 0, other = 0;
  for (int u = u0; u <= u1; ++u) {
    const double v_line = e.row_at(u);
    const int v_b = static_cast<int>(std::floor(v_line - gap_px)), v_a = v_b - run_px + 1;
    if (v_a < 0 || v_b >= mask.rows) continue;
    ++n;
    int ground = 0;
    for (int v = v_a; v <= v_b; ++v) ground += mask.at<std::uint8_t>(v, u) > 127;
    other += 2 * ground <= run_px;
  }
  return n > 0 && 2 * other >= n;
}
}  // namespace

// ----------------------------------------------------------- the pipeline ---

EdgeSelection select_ground_edges(const LineSegments& lines, const cv::Mat& ground_mask, const EdgeSelectionOptions& opt,
                                  const Eigen::Vector3d* vertical_vp) {
  opt.check();
  EdgeSelection res;
  auto& dg = res.diag;
  dg.n_input = static_cast<int>(lines.size());
  if (ground_mask.empty()) {
    warn(dg, "empty ground mask");
    return res;
  }
  if (ground_mask.type() != CV_8UC1) {
    warn(dg, "ground mask must be CV_8UC1 (255 = ground)");
    return res;
  }
  const int w = ground_mask.cols, h = ground_mask.rows;
  res.boundary = ground_boundary_curve(ground_mask, opt.closing_kernel, opt.curve_border_px, opt.min_hole_fraction);
  if (res.boundary.empty()) {
    warn(dg, "no ground boundary in the mask (no ground, or ground everywhere)");
    return res;
  }
  if (lines.empty()) {
    warn(dg, "no line segments");
    return res;
  }
  const CurveIndex curve(res.boundary, w, h, std::max(opt.close_px, opt.extend_px));

  // Filter: finite, inside the mask, non-vertical, in I_close.
  LineSegments close;
  int outside = 0;
  const double max_abs_angle = 90.0 - opt.vertical_deg;
  for (const LineSegment& raw : lines) {
    if (!raw.p0.allFinite() || !raw.p1.allFinite() || raw.length() <= 0) continue;
    const LineSegment s = raw.left_to_right();
    if (s.u_min() < -1 || s.u_max() > w || std::min(s.p0.y(), s.p1.y()) < -1 ||
        std::max(s.p0.y(), s.p1.y()) > h) {
      ++outside;
      continue;
    }
    if (std::abs(s.angle_deg()) > max_abs_angle) continue;
    if (vertical_vp && opt.vertical_vp_deg > 0 && angle_to_vanishing_point(s, *vertical_vp) < opt.vertical_vp_deg)
      continue;
    ++dg.n_non_vertical;
    if (!curve.within(s, opt.close_px)) continue;
    if (opt.require_ground_below &&
        !ground_below_edge(s, ground_mask, opt.ground_below_px, opt.ground_run_px, opt.ground_below_fraction))
      continue;
    if (opt.non_ground_above_px > 0 && !non_ground_above_edge(s, ground_mask, opt.non_ground_above_px, opt.ground_run_px))
      continue;
    close.push_back(s);
  }
  if (outside > 0) warn(dg, std::to_string(outside) + " segment(s) outside the mask were dropped");
  dg.n_close = static_cast<int>(close.size());

  // Join broken collinear pieces (each join is checked against I_close again).
  if (opt.pre_merge) {
    bool changed = true;
    for (int pass = 0; changed && pass < 100; ++pass) {
      changed = false;
      std::sort(close.begin(), close.end(),
                [](const LineSegment& a, const LineSegment& b) { return a.p0.x() < b.p0.x(); });
      for (size_t i = 0; i < close.size() && !changed; ++i)
        for (size_t j = 0; j < close.size() && !changed; ++j) {
          if (i == j || !joinable(close[i], close[j], opt.pre_merge_dist, opt.pre_merge_angle_deg)) continue;
          const LineSegment joined = LineSegment{close[i].p0, close[j].p1}.left_to_right();
          if (!curve.within(joined, opt.close_px)) continue;
          close[i] = joined;
          close.erase(close.begin() + static_cast<long>(j));
          changed = true;
        }
    }
  }
  for (const LineSegment& s : close)
    if (s.length() >= opt.min_length) res.candidates.push_back(s);
  dg.n_candidates = static_cast<int>(res.candidates.size());
  if (res.candidates.empty()) {
    warn(dg, "no line segment close to the ground boundary");
    return res;
  }

  // Greedy maximisation of F = C(S) under I_ovlp.
  LineSegments S;
  for (int i : greedy_select(res.candidates, opt.overlap_px)) S.push_back(res.candidates[i]);
  dg.n_greedy = static_cast<int>(S.size());
  dg.greedy_coverage_px = horizontal_coverage(S);
  std::sort(S.begin(), S.end(), [](const LineSegment& a, const LineSegment& b) {
    return a.u_min() < b.u_min() || (a.u_min() == b.u_min() && a.u_max() < b.u_max());
  });

  // Post 1: cut the (< overlap_px) residual overlaps at their middle.
  if (opt.trim_overlaps)
    for (size_t i = 0; i + 1 < S.size(); ++i) {
      LineSegment& a = S[i];
      LineSegment& b = S[i + 1];
      if (a.u_max() <= b.u_min()) continue;
      const double m = 0.5 * (a.u_max() + b.u_min());
      if (m > a.u_min() && m < b.u_max()) {
        a.p1 = at_x(a, m);
        b.p0 = at_x(b, m);
      }
    }
  // Post 2: drop tiny edges.
  std::erase_if(S, [&](const LineSegment& s) { return s.length() < opt.post_short; });
  // Post 3: merge collinear neighbours.
  for (size_t i = 0; i + 1 < S.size();) {
    const LineSegment& a = S[i];
    const LineSegment& b = S[i + 1];
    const bool col = angle_between_deg(a, b) < opt.merge_angle_deg &&
                     ((point_line_distance(b.p0, a) < opt.merge_dist && point_line_distance(b.p1, a) < opt.merge_dist) ||
                      (point_line_distance(a.p0, b) < opt.merge_dist && point_line_distance(a.p1, b) < opt.merge_dist));
    if (col) {
      S[i] = LineSegment{a.p0, b.p1};
      S.erase(S.begin() + static_cast<long>(i) + 1);
      // The joined edge may now be collinear with its left neighbour, which a
      // short piece of another slant kept apart (cabinet keyframe 7: a 25 px
      // piece at -6 deg between two halves of one floor line at 4-7 deg).
      if (i > 0) --i;
    } else {
      ++i;
    }
  }
  // Post 4: bind close endpoints of neighbours.
  for (size_t i = 0; i + 1 < S.size(); ++i)
    if ((S[i].p1 - S[i + 1].p0).norm() < opt.bind_px) {
      const Eigen::Vector2d mid = 0.5 * (S[i].p1 + S[i + 1].p0);
      S[i].p1 = mid;
      S[i + 1].p0 = mid;
    }
  // Post 5: extend the outer ends to the image border along the edge.
  if (opt.extend_px > 0 && !S.empty()) {
    LineSegment& first = S.front();
    const Eigen::Vector2d dl = (first.p0 - first.p1).normalized();
    const LineSegment ext_l{to_border(first.p0, dl, w, h), first.p1};
    if (curve.within(ext_l, opt.extend_px)) first = ext_l;
    LineSegment& last = S.back();
    const Eigen::Vector2d dr = (last.p1 - last.p0).normalized();
    const LineSegment ext_r{last.p0, to_border(last.p1, dr, w, h)};
    if (curve.within(ext_r, opt.extend_px)) last = ext_r;
  }
  for (LineSegment& s : S) s = s.left_to_right();
  std::erase_if(S, [](const LineSegment& s) { return !(s.length() > 0); });
  res.edges = std::move(S);
  dg.coverage_px = horizontal_coverage(res.edges);
  return res;
}

cv::Mat draw_edge_selection(const cv::Mat& bgr, const EdgeSelection& sel) {
  cv::Mat out;
  if (bgr.channels() == 1)
    cv::cvtColor(bgr, out, cv::COLOR_GRAY2BGR);
  else
    out = bgr.clone();
  for (const auto& p : sel.boundary) cv::circle(out, {int(p.x()), int(p.y())}, 1, {0, 255, 255}, -1);
  const auto pt = [](const Eigen::Vector2d& p) { return cv::Point2d(p.x(), p.y()); };
  for (const auto& s : sel.candidates) cv::line(out, pt(s.p0), pt(s.p1), {160, 160, 160}, 1, cv::LINE_AA);
  for (const auto& s : sel.edges) {
    cv::line(out, pt(s.p0), pt(s.p1), {0, 0, 255}, 2, cv::LINE_AA);
    cv::circle(out, pt(s.p0), 4, {255, 0, 0}, 2);
    cv::circle(out, pt(s.p1), 4, {0, 255, 0}, 2);
  }
  return out;
}

void CeilingEdgeOptions::check() const {
  if (!(wall_below_px >= 0) || !(boundary_tol_px >= 0) || !(boundary_min_px >= 0) || !std::isfinite(wall_below_px) ||
      !std::isfinite(boundary_tol_px) || !std::isfinite(boundary_min_px))
    throw Error("ceiling edge options must be finite and >= 0");
}

EdgeSelection select_ceiling_edges(const LineSegments& lines, const cv::Mat& ceiling_mask,
                                   const EdgeSelectionOptions& opt, const Eigen::Vector3d* vertical_vp,
                                   const CeilingEdgeOptions& co) {
  co.check();
  // Turned upside down, the ceiling is a region at the image bottom bounded
  // by its wall edges, and every rule of the ground selection (edge close to
  // the boundary, region "below" it, no 3D verticals) reads the same.
  const double last = ceiling_mask.empty() ? 0.0 : ceiling_mask.rows - 1.0;
  const auto flip = [last](const Eigen::Vector2d& p) { return Eigen::Vector2d(p.x(), last - p.y()); };
  LineSegments flipped;
  flipped.reserve(lines.size());
  for (const auto& l : lines) flipped.push_back(l.flipped_rows(last));
  cv::Mat mask;
  if (!ceiling_mask.empty()) cv::flip(ceiling_mask, mask, 0);
  // Holes in the ceiling region are lamps and vents on the ceiling plane,
  // not objects standing in the room: only the outer contour is xi.
  EdgeSelectionOptions o = opt;
  o.min_hole_fraction = 1.0;
  o.non_ground_above_px = co.wall_below_px;
  if (co.boundary_tol_px > 0 && !mask.empty() && mask.type() == CV_8UC1) {
    const std::vector<Eigen::Vector2d> xi =
        ground_boundary_curve(mask, o.closing_kernel, o.curve_border_px, o.min_hole_fraction);
    // Runs of adjacent contour points (xi has gaps where it met the border).
    std::size_t start = 0;
    for (std::size_t k = 1; k <= xi.size(); ++k) {
      if (k < xi.size() && (xi[k] - xi[k - 1]).norm() <= 1.5) continue;
      std::vector<cv::Point2f> run, poly;
      for (std::size_t j = start; j < k; ++j) run.emplace_back(static_cast<float>(xi[j].x()), static_cast<float>(xi[j].y()));
      start = k;
      if (run.size() < 2) continue;
      cv::approxPolyDP(run, poly, co.boundary_tol_px, false);
      for (std::size_t j = 1; j < poly.size(); ++j) {
        const LineSegment seg{Eigen::Vector2d(poly[j - 1].x, poly[j - 1].y), Eigen::Vector2d(poly[j].x, poly[j].y)};
        if (seg.length() >= co.boundary_min_px) flipped.push_back(seg);
      }
    }
  }
  std::optional<Eigen::Vector3d> vvp;
  if (vertical_vp) vvp = Eigen::Vector3d(vertical_vp->x(), last * vertical_vp->z() - vertical_vp->y(), vertical_vp->z());
  EdgeSelection sel = select_ground_edges(flipped, mask, o, vvp ? &*vvp : nullptr);
  for (auto& p : sel.boundary) p = flip(p);
  for (auto* set : {&sel.candidates, &sel.edges})
    for (auto& e : *set) e = e.flipped_rows(last).left_to_right();
  return sel;
}

}  // namespace popslam
