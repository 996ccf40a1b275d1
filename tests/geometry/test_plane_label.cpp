#include <gtest/gtest.h>

#include "popslam/geometry/plane_label.h"

namespace popslam {
namespace {

TEST(PlaneLabel, NamesParseBackAndOthersDoNot) {
  for (const PlaneLabel l : {PlaneLabel::kNone, PlaneLabel::kGround, PlaneLabel::kWall, PlaneLabel::kCeiling})
    EXPECT_EQ(parse_plane_label(label_name(l)), l);
  EXPECT_STREQ(label_name(PlaneLabel::kGround), "ground");
  EXPECT_STREQ(label_name(PlaneLabel::kWall), "wall");
  EXPECT_STREQ(label_name(PlaneLabel::kCeiling), "ceiling");
  EXPECT_STREQ(label_name(PlaneLabel::kNone), "none");
  EXPECT_FALSE(parse_plane_label("floor"));
  EXPECT_FALSE(parse_plane_label("Wall"));
  EXPECT_FALSE(parse_plane_label(""));
}

TEST(PlaneLabel, ColoursOfTheOutputs) {
  EXPECT_EQ(label_color(PlaneLabel::kGround), cv::Vec3b(60, 180, 60));
  EXPECT_EQ(label_color(PlaneLabel::kWall), cv::Vec3b(200, 120, 40));
  EXPECT_EQ(label_color(PlaneLabel::kCeiling), cv::Vec3b(40, 200, 220));
  EXPECT_EQ(label_color(PlaneLabel::kNone), cv::Vec3b(128, 128, 128));
}

}  // namespace
}  // namespace popslam
