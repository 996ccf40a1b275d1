// popslam report on hand-made run folders (tests/report/run_fixture.h):
// the file it writes, what it says of missing files, corrupt input. (Run
// folders are not called "run": run_cli keeps its scratch there.)
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <set>

#include "../report/run_fixture.h"
#include "cli_run.h"

namespace popslam::testing {
namespace {

TEST(CliReport, WritesOneFileAndSaysWhere) {
  const fs::path d = cli_temp_dir() / "run_folder";
  write_run_fixture(d);
  const CliRun r = run_cli("report " + quote(d.string()));
  if (r.code == 2 && r.err.find("without the report viewer") != std::string::npos) GTEST_SKIP() << r.err;
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("report.html"), std::string::npos) << r.out;
  const std::string html = slurp(d / "report.html");
  EXPECT_NE(html.find("<!doctype html>"), std::string::npos);
  // No temporary file left beside it.
  for (const auto& e : fs::directory_iterator(d)) EXPECT_EQ(e.path().filename().string().find(".partial"), std::string::npos);
  // Same run, same bytes; --out elsewhere.
  const fs::path other = cli_temp_dir() / "other.html";
  ASSERT_EQ(run_cli("report " + quote(d.string()) + " --out " + quote(other.string())).code, 0);
  EXPECT_EQ(slurp(other), html);
}

TEST(CliReport, MissingFilesAreNotedNotFatal) {
  const fs::path d = cli_temp_dir() / "run_folder";
  write_run_fixture(d);
  fs::remove(d / "cloud.ply");
  fs::remove(d / "planes.json");
  const CliRun r = run_cli("report " + quote(d.string()));
  if (r.code == 2 && r.err.find("without the report viewer") != std::string::npos) GTEST_SKIP() << r.err;
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string html = slurp(d / "report.html");
  EXPECT_NE(html.find("missing cloud.ply"), std::string::npos);
  EXPECT_NE(html.find("missing planes.json"), std::string::npos);
}

TEST(CliReport, CorruptPlanesJsonIsExit2NamingTheFile) {
  const fs::path d = cli_temp_dir() / "run_folder";
  write_run_fixture(d);
  write_text(d / "planes.json", "{\"planes\": [");
  const CliRun r = run_cli("report " + quote(d.string()));
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err.rfind("error: " + (d / "planes.json").string() + ": ", 0), 0u) << r.err;
  EXPECT_FALSE(fs::exists(d / "report.html"));
}

TEST(CliReport, CorruptEdgesFileIsExit2NamingTheFile) {
  const fs::path d = cli_temp_dir() / "run_folder";
  write_run_fixture(d);
  write_text(d / "edges" / "b.json", "{\"image\": [64, 48], \"edges\": [{\"p0\": [1, 2]");
  const CliRun r = run_cli("report " + quote(d.string()));
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err.rfind("error: " + (d / "edges" / "b.json").string() + ": ", 0), 0u) << r.err;
  EXPECT_FALSE(fs::exists(d / "report.html"));
}

TEST(CliReport, NotAFolderIsExit2) {
  const CliRun r = run_cli("report " + quote((cli_temp_dir() / "absent").string()));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("not a folder"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace popslam::testing

namespace popslam::testing {
namespace {

// What `popslam run` writes for the report: stats.json per_keyframe (one
// entry per keyframe in every column) and config.yaml, with which the run
// comes out the same without its command-line overrides.
TEST(CliReport, RunWritesPerKeyframeRowsAndItsConfiguration) {
  const fs::path room = cli_temp_dir() / "room";
  ASSERT_EQ(run_cli("synth --preset room --frames 20 --out " + quote(room.string())).code, 0);
  const fs::path out = cli_temp_dir() / "run_folder";
  const CliRun r = run_cli("run --dataset " + quote(room.string()) + " --camera " + quote((room / "calib.yaml").string()) +
                           " --masks " + quote((room / "masks").string()) +
                           " --init-from-gt --keyframe-every 4 --no-progress --out " + quote(out.string()));
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json stats = nlohmann::json::parse(slurp(out / "stats.json"));
  const auto n = stats["keyframes"].get<std::size_t>();
  EXPECT_EQ(n, 5u);  // frames 0, 4, ..., 16 of 20
  const nlohmann::json& pk = stats["per_keyframe"];
  for (const char* k : {"t", "stem", "source", "reason", "planes_measured", "landmarks", "factors", "under_constrained"})
    EXPECT_EQ(pk[k].size(), n) << k;
  for (const char* k : {"odometry", "popup", "optimisation", "total"}) EXPECT_EQ(pk["ms"][k].size(), n) << k;
  EXPECT_EQ(pk["stem"][0], "0.000000");  // the synthetic room's first rgb stem
  EXPECT_GT(pk["factors"].back().get<int>(), pk["factors"].front().get<int>());  // the graph grew
  // config.yaml stands for the command line's --masks, --init-from-gt and --keyframe-every.
  const fs::path again = cli_temp_dir() / "again";
  ASSERT_EQ(run_cli("run --dataset " + quote(room.string()) + " --camera " + quote((room / "calib.yaml").string()) +
                    " --config " + quote((out / "config.yaml").string()) + " --no-progress --out " + quote(again.string()))
                .code,
            0);
  EXPECT_EQ(slurp(again / "trajectory.txt"), slurp(out / "trajectory.txt"));
  // edges/<stem>.json per keyframe: the selected edges in the image, each
  // wall's plane a landmark of planes.json; the room's walls give some.
  std::set<int> ids;
  const nlohmann::json planes = nlohmann::json::parse(slurp(out / "planes.json"));  // named: a temporary's ["planes"] would dangle
  for (const auto& p : planes["planes"]) ids.insert(p["id"].get<int>());
  int with_plane = 0;
  for (const auto& stem : pk["stem"]) {
    const fs::path f = out / "edges" / (stem.get<std::string>() + ".json");
    ASSERT_TRUE(fs::exists(f)) << f;
    const nlohmann::json e = nlohmann::json::parse(slurp(f));
    EXPECT_EQ(e["image"], (nlohmann::json{640, 480})) << f;
    for (const auto& x : e["edges"]) {
      const int plane = x["plane"].get<int>();
      if (plane >= 0) ++with_plane;
      EXPECT_TRUE(plane == -1 || ids.count(plane) == 1) << f << ": plane " << plane << " is not in planes.json";
      for (const char* end : {"p0", "p1"}) {
        EXPECT_GE(x[end][0].get<double>(), -1.0) << f;
        EXPECT_LE(x[end][0].get<double>(), 640.0) << f;
        EXPECT_GE(x[end][1].get<double>(), -1.0) << f;
        EXPECT_LE(x[end][1].get<double>(), 480.0) << f;
      }
    }
  }
  EXPECT_GT(with_plane, 0);
  EXPECT_FALSE(fs::exists(out / ".popslam-partial"));  // written through the staging folder
  // With the dataset, the report has eval-depth's and eval-planes' figures (the room has GT depth).
  const CliRun rep = run_cli("report " + quote(out.string()) + " --dataset " + quote(room.string()));
  if (rep.code == 2 && rep.err.find("without the report viewer") != std::string::npos) return;
  ASSERT_EQ(rep.code, 0) << rep.err;
  const std::string html = slurp(out / "report.html");
  EXPECT_NE(html.find("\"mean_abs_error_m\""), std::string::npos);
  EXPECT_NE(html.find("\"mean_normal_error_deg\""), std::string::npos);
  EXPECT_NE(html.find("\"map_eval_missing\":null"), std::string::npos);
  // Without it, the report says so.
  ASSERT_EQ(run_cli("report " + quote(out.string())).code, 0);
  EXPECT_NE(slurp(out / "report.html").find("no --dataset: no depth or plane-normal figures"), std::string::npos);
}

}  // namespace
}  // namespace popslam::testing
