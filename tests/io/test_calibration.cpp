#include <gtest/gtest.h>

#include "popslam/core/error.h"
#include "popslam/io/calibration.h"
#include "test_util.h"

using namespace popslam;
using popslam::test::input_error_of;
using popslam::test::ScratchDir;

TEST(Calibration, Presets) {
  const Camera fr3 = load_camera("tum-fr3");
  EXPECT_EQ(fr3.fx(), 535.4);
  EXPECT_EQ(fr3.fy(), 539.2);
  EXPECT_EQ(fr3.cx(), 320.1);
  EXPECT_EQ(fr3.cy(), 247.6);
  EXPECT_TRUE(fr3.is_standard());
  const Camera fr1 = load_camera("tum-fr1");
  EXPECT_EQ(fr1.fx(), 517.306408);
  EXPECT_EQ(fr1.distortion().k1, 0.262383);
  EXPECT_EQ(fr1.distortion().k3, 1.163314);
  const Camera fr2 = load_camera("tum-fr2");
  EXPECT_EQ(fr2.cy(), 249.701764);
  EXPECT_EQ(fr2.distortion().p2, -0.000105);
  const Camera icl = load_camera("icl");
  EXPECT_EQ(icl.fx(), 481.20);
  EXPECT_EQ(icl.fy(), -480.00);  // as ICL-NUIM states it; see to_standard_convention
  EXPECT_EQ(icl.width(), 640);
  EXPECT_EQ(icl.height(), 480);
  EXPECT_FALSE(icl.is_standard());
}

TEST(Calibration, YamlRoundTrip) {
  ScratchDir d;
  const Camera cams[] = {load_camera("tum-fr1"), load_camera("tum-fr3"), load_camera("icl"),
                         Camera(1.0 / 3.0, 2.0 / 7.0, 0.1, 1e-9, 17, 5)};
  for (const Camera& c : cams) {
    write_camera_yaml(d.file("cam.yaml"), c);
    const Camera r = load_camera(d.file("cam.yaml"));
    // 17 significant digits: exact round trip of doubles.
    EXPECT_EQ(r.fx(), c.fx());
    EXPECT_EQ(r.fy(), c.fy());
    EXPECT_EQ(r.cx(), c.cx());
    EXPECT_EQ(r.cy(), c.cy());
    EXPECT_EQ(r.width(), c.width());
    EXPECT_EQ(r.height(), c.height());
    EXPECT_EQ(r.distortion().k1, c.distortion().k1);
    EXPECT_EQ(r.distortion().k2, c.distortion().k2);
    EXPECT_EQ(r.distortion().p1, c.distortion().p1);
    EXPECT_EQ(r.distortion().p2, c.distortion().p2);
    EXPECT_EQ(r.distortion().k3, c.distortion().k3);
  }
}

TEST(Calibration, BadFiles) {
  ScratchDir d;
  d.write("zero.yaml", "fx: 0\nfy: 500\ncx: 320\ncy: 240\nwidth: 640\nheight: 480\n");
  std::string msg = input_error_of([&] { load_camera(d.file("zero.yaml")); });
  EXPECT_NE(msg.find("zero.yaml:1:"), std::string::npos) << msg;
  EXPECT_NE(msg.find("focal"), std::string::npos) << msg;

  d.write("unknown.yaml", "fx: 500\nfy: 500\ncx: 320\ncy: 240\nwidth: 640\nheight: 480\nk4: 0.1\n");
  msg = input_error_of([&] { load_camera(d.file("unknown.yaml")); });
  EXPECT_NE(msg.find("unknown.yaml:7:"), std::string::npos) << msg;
  EXPECT_NE(msg.find("'k4'"), std::string::npos) << msg;

  d.write("missing.yaml", "fx: 500\nfy: 500\ncx: 320\ncy: 240\nwidth: 640\n");
  msg = input_error_of([&] { load_camera(d.file("missing.yaml")); });
  EXPECT_NE(msg.find("'height'"), std::string::npos) << msg;

  d.write("badval.yaml", "fx: 500\nfy: abc\ncx: 320\ncy: 240\nwidth: 640\nheight: 480\n");
  msg = input_error_of([&] { load_camera(d.file("badval.yaml")); });
  EXPECT_NE(msg.find("badval.yaml:2:"), std::string::npos) << msg;

  d.write("syntax.yaml", "fx: [500\n");
  msg = input_error_of([&] { load_camera(d.file("syntax.yaml")); });
  EXPECT_NE(msg.find("syntax.yaml"), std::string::npos) << msg;

  msg = input_error_of([] { load_camera("tum-fr4"); });
  EXPECT_NE(msg.find("tum-fr4"), std::string::npos) << msg;

  // A repeated key would silently keep its first value.
  d.write("dup.yaml", "fx: 500\nfy: 500\ncx: 320\ncy: 240\nwidth: 640\nheight: 480\nfx: 600\n");
  msg = input_error_of([&] { load_camera(d.file("dup.yaml")); });
  EXPECT_NE(msg.find("dup.yaml:7: duplicate key 'fx' (first at line 1)"), std::string::npos) << msg;

  // A folder: a message naming it, not a stream error.
  msg = input_error_of([&] { load_camera(d.str()); });
  EXPECT_EQ(msg, d.str() + ": is a directory, not a file");
}
