// The report's pieces (report/): base64, the PLY reader, the keyframe
// choice for images, the data of a run folder (notes of what is missing)
// and the HTML assembly.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstring>

#include "popslam/core/error.h"
#include "popslam/report/base64.h"
#include "popslam/report/keyframe_thumbnails.h"
#include "popslam/report/ply_cloud.h"
#include "popslam/report/report_assets.h"
#include "popslam/report/report_data.h"
#include "popslam/report/report_html.h"
#include "run_fixture.h"

namespace fs = std::filesystem;
using namespace popslam;
using popslam::testing::write_run_fixture;
using popslam::testing::write_text;

namespace {

fs::path temp_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("popslam_report_" + std::to_string(::getpid())) / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// The file and message of the InputError report_data throws on o's folder
// (a test failure when it throws none).
std::pair<std::string, std::string> report_error(const ReportOptions& o) {
  try {
    report_data(o);
  } catch (const InputError& e) {
    return {e.file(), e.what()};
  }
  ADD_FAILURE() << "no InputError";
  return {};
}

bool has_note(const nlohmann::json& data, const std::string& part) {
  for (const auto& n : data["notes"])
    if (n.get<std::string>().find(part) != std::string::npos) return true;
  return false;
}

}  // namespace

TEST(Base64, Rfc4648Vectors) {
  // RFC 4648 section 10.
  const std::pair<const char*, const char*> v[] = {{"", ""},         {"f", "Zg=="},         {"fo", "Zm8="},
                                                   {"foo", "Zm9v"},  {"foob", "Zm9vYg=="},  {"fooba", "Zm9vYmE="},
                                                   {"foobar", "Zm9vYmFy"}};
  for (const auto& [in, out] : v) EXPECT_EQ(base64_encode(in, std::strlen(in)), out) << in;
}

TEST(PlyCloud, ReadsBinaryAndThins) {
  const fs::path d = temp_dir("ply_binary");
  const fs::path p = d / "cloud.ply";
  {
    std::ofstream os(p, std::ios::binary);
    os << "ply\nformat binary_little_endian 1.0\nelement vertex 5\nproperty float x\nproperty float y\n"
          "property float z\nproperty uchar red\nproperty uchar green\nproperty uchar blue\nproperty uchar label\n"
          "property int plane\nend_header\n";
    for (int i = 0; i < 5; ++i) {
      const float xyz[3] = {static_cast<float>(i), 2.f * i, -1.f};
      const unsigned char rgbl[4] = {static_cast<unsigned char>(10 * i), 7, 9, 1};
      const int plane = i;
      os.write(reinterpret_cast<const char*>(xyz), sizeof xyz);
      os.write(reinterpret_cast<const char*>(rgbl), sizeof rgbl);
      os.write(reinterpret_cast<const char*>(&plane), sizeof plane);
    }
  }
  const PlyCloud all = read_ply_cloud(p.string(), 100);
  EXPECT_EQ(all.total, 5u);
  ASSERT_EQ(all.xyz.size(), 15u);
  EXPECT_EQ(all.xyz[3 * 4 + 1], 8.f);
  EXPECT_EQ(all.rgb[3 * 4], 40);
  // At most 2 of 5: every ceil(5 / 2) = 3rd vertex, 0 and 3.
  const PlyCloud two = read_ply_cloud(p.string(), 2);
  ASSERT_EQ(two.xyz.size(), 6u);
  EXPECT_EQ(two.xyz[3], 3.f);
}

TEST(PlyCloud, TruncatedAndMalformedFilesAreInputErrors) {
  const fs::path d = temp_dir("ply_bad");
  write_text(d / "short.ply", "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\n"
                              "property float y\nproperty float z\nend_header\nabc");
  EXPECT_THROW(read_ply_cloud((d / "short.ply").string(), 10), InputError);
  write_text(d / "noxyz.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float u\nend_header\n1\n");
  EXPECT_THROW(read_ply_cloud((d / "noxyz.ply").string(), 10), InputError);
  write_text(d / "text.ply", "hello\n");
  EXPECT_THROW(read_ply_cloud((d / "text.ply").string(), 10), InputError);
  EXPECT_THROW(read_ply_cloud((d / "absent.ply").string(), 10), InputError);
}

TEST(Thumbnails, KeyframesSpreadOverTheRun) {
  EXPECT_EQ(thumbnail_keyframes(3, 10), (std::vector<int>{0, 1, 2}));
  const std::vector<int> k = thumbnail_keyframes(2000, 300);
  ASSERT_EQ(k.size(), 300u);
  EXPECT_EQ(k.front(), 0);
  EXPECT_EQ(k.back(), 1999);  // the run's end is shown
  EXPECT_TRUE(std::is_sorted(k.begin(), k.end()));
  EXPECT_TRUE(thumbnail_keyframes(50, 0).empty());
}

TEST(ReportData, FullFixtureHasNoNotesButTheImages) {
  const fs::path d = temp_dir("full");
  write_run_fixture(d);
  ReportOptions o;
  o.run_dir = d.string();
  const nlohmann::json data = report_data(o);
  EXPECT_EQ(data["planes"].size(), 2u);
  EXPECT_EQ(data["keyframes"]["t"].size(), 4u);
  EXPECT_DOUBLE_EQ(data["keyframes"]["t"][3].get<double>(), 1.5);  // seconds from the first keyframe
  EXPECT_EQ(data["cloud"]["count"], 10u);
  const auto& pk = data["per_keyframe"];
  ASSERT_FALSE(pk.is_null());
  // "total" is the sum of the others: the stacked plot shows only stages.
  EXPECT_EQ(pk["stage_names"], (nlohmann::json{"odometry", "popup"}));
  EXPECT_EQ(pk["source"], (nlohmann::json{0, 1, 1, 0}));
  EXPECT_TRUE(has_note(data, "missing labels/"));
  EXPECT_TRUE(has_note(data, "missing depth/"));
  EXPECT_FALSE(has_note(data, "planes.json"));
  EXPECT_FALSE(has_note(data, "edges/"));
  EXPECT_TRUE(data["eval"].is_null());  // no ground truth
  // No --dataset: the depth and plane figures are said to be missing, not an error.
  EXPECT_NE(data["map_eval_missing"].get<std::string>().find("no --dataset"), std::string::npos);
  // The edges of every keyframe shown, to 0.1 px, with their planes.
  ASSERT_EQ(data["edges"].size(), 4u);
  EXPECT_EQ(data["edges"]["3"]["size"], (nlohmann::json{64, 48}));
  EXPECT_EQ(data["edges"]["3"]["lines"], (nlohmann::json{{0.0, 30.0, 40.0, 28.0, 1}, {41.0, 28.0, 63.0, 20.0, -1}}));
}

TEST(ReportData, EdgesOfTheShownKeyframesOnly) {
  const fs::path d = temp_dir("edges_few");
  write_run_fixture(d);
  ReportOptions o;
  o.run_dir = d.string();
  o.thumbnails.max_keyframes = 2;  // keyframes 0 and 3
  const nlohmann::json data = report_data(o);
  ASSERT_EQ(data["edges"].size(), 2u);
  EXPECT_TRUE(data["edges"].contains("0"));
  EXPECT_TRUE(data["edges"].contains("3"));
}

TEST(ReportData, MissingEdgesAreNotedAndTheRestShown) {
  const fs::path d = temp_dir("edges_missing");
  write_run_fixture(d);
  fs::remove(d / "edges" / "b.json");
  ReportOptions o;
  o.run_dir = d.string();
  nlohmann::json data = report_data(o);
  EXPECT_TRUE(has_note(data, "edges/: no file for 1 of the 4 keyframes"));
  EXPECT_EQ(data["edges"].size(), 3u);
  fs::remove_all(d / "edges");
  data = report_data(o);
  EXPECT_TRUE(has_note(data, "missing edges/"));
  EXPECT_TRUE(data["edges"].empty());
  EXPECT_EQ(data["planes"].size(), 2u);  // the rest is still there
  EXPECT_EQ(data["cloud"]["count"], 10u);
}

TEST(ReportData, MalformedEdgesFileIsAnInputErrorNamingIt) {
  const fs::path d = temp_dir("edges_bad");
  write_run_fixture(d);
  write_text(d / "edges" / "c.json", R"({"image": [64, 48], "edges": [{"p0": [1, 2], "p1": [3], "plane": 0}]})");
  ReportOptions o;
  o.run_dir = d.string();
  const auto [file, what] = report_error(o);
  EXPECT_EQ(file, (d / "edges" / "c.json").string());
  EXPECT_NE(what.find("edges[0].p1"), std::string::npos) << what;
}

TEST(ReportData, GroundTruthGivesAteAndRpe) {
  const fs::path d = temp_dir("gt");
  write_run_fixture(d);
  // The GT 0.1 m beside the estimate in y at every keyframe: ATE without
  // alignment (stats.json says init gt) is exactly 0.1 m.
  std::string gt;
  for (int i = 0; i < 4; ++i) gt += std::to_string(10 + 0.5 * i) + " " + std::to_string(0.2 * i) + " 0.1 1.2 0 0 0 1\n";
  write_text(d / "groundtruth_keyframes.txt", gt);
  ReportOptions o;
  o.run_dir = d.string();
  const nlohmann::json data = report_data(o);
  ASSERT_FALSE(data["eval"].is_null());
  EXPECT_EQ(data["eval"]["ate"]["align"], "none");
  EXPECT_NEAR(data["eval"]["ate"]["stats"]["rmse"].get<double>(), 0.1, 1e-6);  // text round trip of 1e-7 m
  EXPECT_EQ(data["eval"]["ate_series"]["e"].size(), 4u);
  // The same offset everywhere: no relative error.
  EXPECT_NEAR(data["eval"]["rpe"]["stats"]["trans_rmse_m"].get<double>(), 0.0, 1e-6);
}

TEST(ReportData, PartialFolderSaysWhatIsMissing) {
  const fs::path d = temp_dir("partial");
  write_run_fixture(d);
  fs::remove(d / "planes.json");
  fs::remove(d / "cloud.ply");
  fs::remove(d / "stats.json");
  ReportOptions o;
  o.run_dir = d.string();
  const nlohmann::json data = report_data(o);
  EXPECT_TRUE(has_note(data, "missing planes.json"));
  EXPECT_TRUE(has_note(data, "missing cloud.ply"));
  EXPECT_TRUE(has_note(data, "missing stats.json"));
  EXPECT_EQ(data["keyframes"]["t"].size(), 4u);  // the rest is still shown
}

TEST(ReportData, CorruptPlanesJsonIsAnInputError) {
  const fs::path d = temp_dir("corrupt");
  write_run_fixture(d);
  write_text(d / "planes.json", "{\"planes\": [ {\"id\": 0, ");
  ReportOptions o;
  o.run_dir = d.string();
  EXPECT_EQ(report_error(o).first, (d / "planes.json").string());
  write_text(d / "planes.json", R"({"planes": [{"id": 0, "label": "wall", "polygon": [[0, 1]]}]})");
  EXPECT_THROW(report_data(o), InputError);
}

TEST(ReportHtml, SelfContainedAndDeterministic) {
  if (!report_viewer_built()) GTEST_SKIP() << "built without web/node_modules";
  const fs::path d = temp_dir("html");
  write_run_fixture(d);
  ReportOptions o;
  o.run_dir = d.string();
  nlohmann::json data = report_data(o);
  data["title"] = "a </script><script>alert(1)</script> name";
  const std::string html = report_html(data);
  EXPECT_EQ(html, report_html(data));
  // The data cannot close its element; no file or address is loaded.
  EXPECT_EQ(html.find("</script><script>alert"), std::string::npos);
  EXPECT_EQ(html.find("src=\"http"), std::string::npos);
  EXPECT_EQ(html.find("<script src="), std::string::npos);
  EXPECT_EQ(html.find("<link"), std::string::npos);
  EXPECT_NE(html.find("data-module=\"three\""), std::string::npos);
}
