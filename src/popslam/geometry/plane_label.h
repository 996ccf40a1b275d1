#pragma once
// The semantic label of a plane (Pop-up SLAM Sec. III): ground, wall or
// ceiling. A vocabulary type of every stage from the pop-up to the outputs.
#include <cstdint>
#include <opencv2/core.hpp>
#include <optional>
#include <string_view>

namespace popslam {

/// Semantic label, also the value written to labels.png.
enum class PlaneLabel : std::uint8_t { kNone = 0, kGround = 1, kWall = 2, kCeiling = 3 };

/// Label name as written to planes.json and popup.json: none | ground | wall | ceiling.
const char* label_name(PlaneLabel l);
/// The label of a name written by label_name; nullopt for any other string.
std::optional<PlaneLabel> parse_plane_label(std::string_view name);
/// Colour (BGR) of a label (ground green, wall blue-ish, ceiling yellow).
cv::Vec3b label_color(PlaneLabel l);

}  // namespace popslam
