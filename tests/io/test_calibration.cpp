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

// Bounds: a field of view of 1 to 179 deg, f in [w / (2 tan 89.5 deg), w / (2 tan 0.5 deg)]
// = [2.79, 36668] px for 640 px (and [2.09, 27501] for 480), principal point in [-w, 2w].
TEST(Calibration, AbsurdIntrinsicsAreRefusedWithFileAndLine) {
  ScratchDir d;
  struct Case {
    const char *fx, *fy, *cx, *cy, *w, *h;
    int line;
    const char* what;
  };
  const Case cases[] = {
      {"1e-300", "500", "320", "240", "640", "480", 1, "fx 1e-300 must be in [2.7926, 36668.4] for a width of 640"},
      {"1e300", "500", "320", "240", "640", "480", 1, "fx 1e+300 must be in"},
      {"0.001", "500", "320", "240", "640", "480", 1, "fx 0.001 must be in"},
      {"2.7", "500", "320", "240", "640", "480", 1, "fx 2.7 must be in"},      // 179.03 deg
      {"36700", "500", "320", "240", "640", "480", 1, "fx 36700 must be in"},  // 0.9991 deg
      {"500", "1e-300", "320", "240", "640", "480", 2, "|fy| 1e-300 must be in [2.09445, 27501.3] for a height of 480"},
      {"500", "-30000", "320", "240", "640", "480", 2, "|fy| 30000 must be in"},
      {"500", "500", "-5000", "240", "640", "480", 3, "cx -5000 must be in [-640, 1280] for a width of 640"},
      {"500", "500", "1281", "240", "640", "480", 3, "cx 1281 must be in"},
      {"500", "500", "320", "-481", "640", "480", 4, "cy -481 must be in [-480, 960]"},
      {"500", "500", "320", "240", "1e12", "480", 5, "width 1e+12 is too large (at most 32768 px)"},
      {"500", "500", "320", "240", "640", "40000", 6, "height 40000 is too large (at most 32768 px)"},
      {"500", "500", "320", "240", "-640", "480", 5, "width must be a positive integer"},
  };
  for (const Case& c : cases) {
    d.write("cam.yaml", std::string("fx: ") + c.fx + "\nfy: " + c.fy + "\ncx: " + c.cx + "\ncy: " + c.cy +
                            "\nwidth: " + c.w + "\nheight: " + c.h + "\n");
    const std::string msg = input_error_of([&] { load_camera(d.file("cam.yaml")); });
    EXPECT_NE(msg.find(d.file("cam.yaml") + ":" + std::to_string(c.line) + ": "), std::string::npos) << msg;
    EXPECT_NE(msg.find(c.what), std::string::npos) << msg;
  }
}

TEST(Calibration, ExtremeButPlausibleIntrinsicsAreKept) {
  ScratchDir d;
  // 2.8 px: 179.0 deg; 36600 px: 1.0017 deg; principal point at the extended image's corners;
  // fy < 0 (ICL-NUIM) by its magnitude; the largest image side.
  const char* ok[] = {
      "fx: 2.8\nfy: 500\ncx: 320\ncy: 240\nwidth: 640\nheight: 480\n",
      "fx: 36600\nfy: 27400\ncx: 320\ncy: 240\nwidth: 640\nheight: 480\n",
      "fx: 500\nfy: 500\ncx: -640\ncy: 960\nwidth: 640\nheight: 480\n",
      "fx: 481.2\nfy: -480\ncx: 319.5\ncy: 239.5\nwidth: 640\nheight: 480\n",
      "fx: 20000\nfy: 10000\ncx: 16383.5\ncy: 100\nwidth: 32768\nheight: 200\n",
  };
  for (const char* text : ok) {
    d.write("cam.yaml", text);
    EXPECT_NO_THROW(load_camera(d.file("cam.yaml"))) << text;
  }
  for (const char* preset : {"tum-fr1", "tum-fr2", "tum-fr3", "icl"}) EXPECT_NO_THROW(load_camera(preset).check(preset));
}
