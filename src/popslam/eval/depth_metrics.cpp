#include "popslam/eval/depth_metrics.h"

#include <Eigen/Geometry>  // cross()
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <map>

#include "popslam/core/error.h"

namespace popslam {

void DepthErrorStats::add(const DepthErrorStats& o) {
  image_pixels += o.image_pixels;
  labelled += o.labelled;
  compared += o.compared;
  sum_abs_error += o.sum_abs_error;
  within += o.within;
}

DepthErrorStats depth_error_stats(const cv::Mat& pred, const cv::Mat& labels, const cv::Mat& gt,
                                  const std::vector<int>& eval_labels, double within_m) {
  if (pred.type() != CV_32F || gt.type() != CV_32F || labels.type() != CV_8U)
    throw Error("depth_error_stats: expects CV_32F depths and CV_8U labels");
  if (pred.size() != gt.size() || pred.size() != labels.size())
    throw Error("depth_error_stats: predicted depth, labels and GT depth differ in size");
  bool use[256] = {};
  for (int l : eval_labels)
    if (l >= 0 && l < 256) use[l] = true;
  DepthErrorStats s;
  s.image_pixels = pred.total();
  for (int v = 0; v < pred.rows; ++v) {
    const float* p = pred.ptr<float>(v);
    const float* g = gt.ptr<float>(v);
    const std::uint8_t* l = labels.ptr<std::uint8_t>(v);
    for (int u = 0; u < pred.cols; ++u) {
      if (!use[l[u]]) continue;
      ++s.labelled;
      if (!(std::isfinite(p[u]) && p[u] > 0 && std::isfinite(g[u]) && g[u] > 0)) continue;
      const double e = std::abs(double(p[u]) - double(g[u]));
      ++s.compared;
      s.sum_abs_error += e;
      if (e <= within_m) ++s.within;
    }
  }
  return s;
}

std::vector<PlaneNormalMatch> match_plane_normals(const cv::Mat& pred_index_in,
                                                  const std::vector<Eigen::Vector3d>& pred_normals,
                                                  const cv::Mat& gt_index_in,
                                                  const std::vector<Eigen::Vector3d>& gt_normals, int min_overlap,
                                                  double min_coverage, int* low_coverage) {
  if (pred_index_in.size() != gt_index_in.size()) throw Error("match_plane_normals: index maps differ in size");
  if (!(min_coverage >= 0 && min_coverage <= 1)) throw Error("match_plane_normals: min_coverage must be in [0, 1]");
  cv::Mat pi, gi;
  pred_index_in.convertTo(pi, CV_32S);
  gt_index_in.convertTo(gi, CV_32S);
  std::vector<std::map<int, int>> overlap(pred_normals.size());
  std::vector<int> pixels(pred_normals.size(), 0);
  for (int v = 0; v < pi.rows; ++v) {
    const int* a = pi.ptr<int>(v);
    const int* b = gi.ptr<int>(v);
    for (int u = 0; u < pi.cols; ++u) {
      if (a[u] < 0 || a[u] >= static_cast<int>(pred_normals.size())) continue;
      ++pixels[a[u]];
      if (b[u] >= 0 && b[u] < static_cast<int>(gt_normals.size())) ++overlap[a[u]][b[u]];
    }
  }
  std::vector<PlaneNormalMatch> out;
  for (std::size_t k = 0; k < pred_normals.size(); ++k) {
    int best = -1, best_n = 0;
    for (const auto& [g, n] : overlap[k])
      if (n > best_n) best = g, best_n = n;
    if (best < 0 || best_n < min_overlap) continue;
    if (best_n < min_coverage * pixels[k]) {
      if (low_coverage) ++*low_coverage;
      continue;
    }
    const Eigen::Vector3d a = pred_normals[k].normalized(), b = gt_normals[best].normalized();
    PlaneNormalMatch m;
    m.pred_index = static_cast<int>(k);
    m.gt_index = best;
    m.overlap = best_n;
    m.pred_pixels = pixels[k];
    m.angle_deg = std::atan2(a.cross(b).norm(), std::abs(a.dot(b))) * 180.0 / M_PI;
    out.push_back(m);
  }
  return out;
}

}  // namespace popslam
