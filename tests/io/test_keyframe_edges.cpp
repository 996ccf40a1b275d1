// OUT/edges/<stem>.json (io/keyframe_edges.h): what the run writes reads
// back the same; each way the file can be malformed is an error naming it.
#include <gtest/gtest.h>

#include "popslam/io/keyframe_edges.h"
#include "test_util.h"

using namespace popslam;
using popslam::test::input_error_of;
using popslam::test::ScratchDir;

TEST(KeyframeEdges, RoundTrip) {
  ScratchDir d;
  KeyframeEdges e;
  e.width = 640;
  e.height = 480;
  e.edges.push_back({Eigen::Vector2d(0.25, 300.5), Eigen::Vector2d(320, 310.125), 7});
  e.edges.push_back({Eigen::Vector2d(321, 311), Eigen::Vector2d(639, 250), -1});
  write_keyframe_edges(d.file("a.json"), e);
  const KeyframeEdges r = read_keyframe_edges(d.file("a.json"));
  EXPECT_EQ(r.width, 640);
  EXPECT_EQ(r.height, 480);
  ASSERT_EQ(r.edges.size(), 2u);
  EXPECT_EQ(r.edges[0].p0, e.edges[0].p0);
  EXPECT_EQ(r.edges[0].p1, e.edges[0].p1);
  EXPECT_EQ(r.edges[0].plane, 7);
  EXPECT_EQ(r.edges[1].plane, -1);
  // No edge is a valid keyframe too (no ground seen).
  write_keyframe_edges(d.file("none.json"), KeyframeEdges{64, 48, {}});
  EXPECT_TRUE(read_keyframe_edges(d.file("none.json")).edges.empty());
}

TEST(KeyframeEdges, MalformedFilesAreInputErrorsNamingThem) {
  ScratchDir d;
  const std::pair<const char*, const char*> bad[] = {
      {"{\"image\": [64, 48], \"edges\": [", "not valid JSON"},
      {"[1, 2]", "not a JSON object"},
      {"{\"edges\": []}", "\"image\""},
      {"{\"image\": [64, 0], \"edges\": []}", "\"image\""},
      {"{\"image\": [64, 48]}", "no \"edges\" array"},
      {"{\"image\": [64, 48], \"edges\": [3]}", "edges[0] is not an object"},
      {"{\"image\": [64, 48], \"edges\": [{\"p0\": [1], \"p1\": [2, 3], \"plane\": 0}]}", "edges[0].p0 is not 2 numbers"},
      {"{\"image\": [64, 48], \"edges\": [{\"p0\": [1, 2], \"p1\": [2, 3], \"plane\": \"wall\"}]}", "no integer \"plane\""},
  };
  for (const auto& [text, why] : bad) {
    d.write("bad.json", text);
    const std::string msg = input_error_of([&] { read_keyframe_edges(d.file("bad.json")); });
    EXPECT_EQ(msg.rfind(d.file("bad.json"), 0), 0u) << msg;
    EXPECT_NE(msg.find(why), std::string::npos) << text << " -> " << msg;
  }
  EXPECT_NE(input_error_of([&] { read_keyframe_edges(d.file("absent.json")); }).find("cannot read"), std::string::npos);
}
