#include "popslam/popup/popup_io.h"

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "popslam/core/error.h"
#include "popslam/io/image_io.h"
#include "popslam/popup/popup.h"

namespace popslam {

namespace {

cv::Vec3b colour_of(const PopupModel& m, int idx) {
  static const cv::Vec3b palette[] = {{60, 60, 230},  {230, 160, 40}, {40, 200, 230}, {200, 60, 200},
                                      {230, 230, 60}, {120, 60, 200}, {60, 150, 255}, {180, 120, 60}};
  if (idx < 0 || idx >= static_cast<int>(m.planes.size())) return {0, 0, 0};
  switch (m.planes[idx].label) {
    case PlaneLabel::kGround: return {40, 200, 40};
    case PlaneLabel::kCeiling: return {200, 80, 40};
    default: return palette[idx % 8];
  }
}

nlohmann::json vec(const Eigen::VectorXd& v) {
  nlohmann::json j = nlohmann::json::array();
  for (int i = 0; i < v.size(); ++i) j.push_back(v(i));
  return j;
}

}  // namespace

cv::Mat draw_popup_overlay(const cv::Mat& image_bgr, const PopupModel& m, double alpha) {
  cv::Mat out;
  if (image_bgr.empty()) out = cv::Mat(m.labels.size(), CV_8UC3, cv::Scalar(0, 0, 0));
  else if (image_bgr.channels() == 1) cv::cvtColor(image_bgr, out, cv::COLOR_GRAY2BGR);
  else out = image_bgr.clone();
  if (m.plane_index.empty() || m.plane_index.size() != out.size()) return out;
  for (int v = 0; v < out.rows; ++v) {
    const std::int16_t* idx = m.plane_index.ptr<std::int16_t>(v);
    cv::Vec3b* px = out.ptr<cv::Vec3b>(v);
    for (int u = 0; u < out.cols; ++u) {
      if (idx[u] < 0) continue;
      const cv::Vec3b c = colour_of(m, idx[u]);
      for (int k = 0; k < 3; ++k) px[u][k] = cv::saturate_cast<std::uint8_t>((1 - alpha) * px[u][k] + alpha * c[k]);
    }
  }
  for (const auto& p : m.planes) {
    if (p.label != PlaneLabel::kWall) continue;
    const cv::Point a(cvRound(p.ground_edge.p0.x()), cvRound(p.ground_edge.p0.y()));
    const cv::Point b(cvRound(p.ground_edge.p1.x()), cvRound(p.ground_edge.p1.y()));
    cv::line(out, a, b, p.good ? cv::Scalar(0, 0, 255) : cv::Scalar(128, 128, 128), 3, cv::LINE_AA);
    cv::circle(out, a, 4, cv::Scalar(0, 255, 255), -1);
    cv::circle(out, b, 4, cv::Scalar(0, 255, 255), -1);
  }
  return out;
}

std::string popup_planes_json(const PopupModel& m, const Camera& cam) {
  nlohmann::json j;
  const SE3& T = m.T_world_cam;
  j["T_world_cam"] = {{"t", vec(T.translation())}, {"q_xyzw", vec(T.quaternion().coeffs())}};
  const auto rph = roll_pitch_height(T);
  j["roll_deg"] = rph.roll * 180 / M_PI;
  j["pitch_deg"] = rph.pitch * 180 / M_PI;
  j["height_m"] = rph.height;
  j["camera"] = {{"fx", cam.fx()}, {"fy", cam.fy()}, {"cx", cam.cx()}, {"cy", cam.cy()},
                 {"width", cam.width()}, {"height", cam.height()}};
  j["warnings"] = m.warnings;
  j["planes"] = nlohmann::json::array();
  for (std::size_t i = 0; i < m.planes.size(); ++i) {
    const PoppedPlane& p = m.planes[i];
    nlohmann::json q;
    q["index"] = i;
    q["label"] = label_name(p.label);
    q["plane_cam"] = vec(p.plane_cam.coeffs());
    q["plane_world"] = vec(p.plane_world.coeffs());
    if (p.label == PlaneLabel::kWall)
      q["ground_edge"] = {vec(p.ground_edge.p0), vec(p.ground_edge.p1)};
    if (p.label == PlaneLabel::kWall) {
      // The edge's height: 0 = its floor contact, > 0 = its ceiling contact.
      q["edge_height"] = p.edge_height;
      q["top_height"] = p.top_height;
      q["top_group"] = p.top_group;  // faces of one object share it (-1: no top)
      q["bottom_height"] = p.bottom_height;
    }
    q["polygon_image"] = nlohmann::json::array();
    for (const auto& v : p.polygon_image) q["polygon_image"].push_back(vec(v));
    q["polygon_world"] = nlohmann::json::array();
    for (const auto& v : p.polygon_world) q["polygon_world"].push_back(vec(v));
    q["distance_to_camera"] = p.distance_to_camera;
    q["good"] = p.good;
    q["pixels"] = m.plane_index.empty() ? 0 : cv::countNonZero(m.plane_index == static_cast<int>(i));
    j["planes"].push_back(q);
  }
  return j.dump(2);
}

void write_popup_outputs(const std::string& out_dir, const PopupModel& m, const Camera& cam, const cv::Mat& image,
                         int cloud_step) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (ec) throw InputError(out_dir, 0, "cannot create output folder: " + ec.message());
  const auto path = [&](const char* name) { return (fs::path(out_dir) / name).string(); };
  write_depth_png(path("depth.png"), m.depth);
  if (!cv::imwrite(path("labels.png"), m.labels)) throw InputError(path("labels.png"), 0, "cannot write");
  if (!cv::imwrite(path("overlay.png"), draw_popup_overlay(image, m)))
    throw InputError(path("overlay.png"), 0, "cannot write");
  {
    std::ofstream f(path("planes.json"));
    if (!f) throw InputError(path("planes.json"), 0, "cannot write");
    f << popup_planes_json(m, cam) << "\n";
  }
  const auto pts = popup_point_cloud(m, cam, image, cloud_step);
  std::ofstream f(path("cloud.ply"), std::ios::binary);
  if (!f) throw InputError(path("cloud.ply"), 0, "cannot write");
  f << "ply\nformat binary_little_endian 1.0\ncomment popslam pop-up, world frame (z up, floor z = 0)\n"
    << "element vertex " << pts.size()
    << "\nproperty float x\nproperty float y\nproperty float z\nproperty uchar red\nproperty uchar green\n"
       "property uchar blue\nend_header\n";
  for (const auto& p : pts) {
    f.write(reinterpret_cast<const char*>(p.p_world.data()), 3 * sizeof(float));
    const std::uint8_t c[3] = {p.r, p.g, p.b};
    f.write(reinterpret_cast<const char*>(c), 3);
  }
  if (!f) throw InputError(path("cloud.ply"), 0, "write failed");
}

}  // namespace popslam
