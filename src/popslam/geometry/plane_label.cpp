#include "popslam/geometry/plane_label.h"

namespace popslam {

const char* label_name(PlaneLabel l) {
  switch (l) {
    case PlaneLabel::kGround: return "ground";
    case PlaneLabel::kWall: return "wall";
    case PlaneLabel::kCeiling: return "ceiling";
    default: return "none";
  }
}

std::optional<PlaneLabel> parse_plane_label(std::string_view name) {
  for (const PlaneLabel l : {PlaneLabel::kNone, PlaneLabel::kGround, PlaneLabel::kWall, PlaneLabel::kCeiling})
    if (name == label_name(l)) return l;
  return std::nullopt;
}

cv::Vec3b label_color(PlaneLabel l) {
  switch (l) {
    case PlaneLabel::kGround: return {60, 180, 60};
    case PlaneLabel::kWall: return {200, 120, 40};
    case PlaneLabel::kCeiling: return {40, 200, 220};
    default: return {128, 128, 128};
  }
}

}  // namespace popslam
