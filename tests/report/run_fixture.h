#pragma once
// A small hand-made run folder (the files `popslam run` writes, pipeline/
// outputs.h) for the report's tests: four keyframes along x, one floor and
// one wall, an ASCII cloud of 10 points, stats.json with per_keyframe, and
// each keyframe's selected edges (edges/<stem>.json, 64x48 images): the
// floor-wall edge of wall 1 and one that gave no wall.
#include <filesystem>
#include <fstream>
#include <string>

namespace popslam::testing {

inline void write_text(const std::filesystem::path& p, const std::string& text) {
  std::filesystem::create_directories(p.parent_path());
  std::ofstream(p) << text;
}

inline void write_run_fixture(const std::filesystem::path& dir) {
  std::filesystem::create_directories(dir);
  std::string kf;
  for (int i = 0; i < 4; ++i) kf += std::to_string(10 + 0.5 * i) + " " + std::to_string(0.2 * i) + " 0 1.2 0 0 0 1\n";
  write_text(dir / "keyframes.txt", kf);
  write_text(dir / "trajectory.txt", kf);
  write_text(dir / "planes.json", R"({"planes": [
    {"id": 0, "label": "ground", "n": [0, 0, 1], "d": 0, "polygon": [[0,0,0],[2,0,0],[2,2,0],[0,2,0]],
     "observations": 4, "first_keyframe": 0, "last_keyframe": 3},
    {"id": 1, "label": "wall", "n": [0, -1, 0], "d": 2, "polygon": [[0,2,0],[2,2,0],[2,2,2],[0,2,2]],
     "observations": 3, "first_keyframe": 1, "last_keyframe": 3}],
    "object_tops": []})");
  write_text(dir / "stats.json", R"({"frames": 4, "keyframes": 4, "init": "gt", "per_keyframe": {
    "t": [10, 10.5, 11, 11.5], "stem": ["a", "b", "c", "d"], "source": ["motion_model", "features", "features", "motion_model"],
    "reason": ["every", "every", "every", "every"], "planes_measured": [1, 2, 2, 1], "landmarks": [1, 2, 2, 2],
    "factors": [2, 5, 8, 10], "under_constrained": [true, false, false, false],
    "ms": {"odometry": [1, 2, 3, 4], "popup": [2, 2, 2, 2], "total": [3, 4, 5, 6]}}})");
  std::string ply = "ply\nformat ascii 1.0\nelement vertex 10\nproperty float x\nproperty float y\nproperty float z\n"
                    "property uchar red\nproperty uchar green\nproperty uchar blue\nend_header\n";
  for (int i = 0; i < 10; ++i) ply += std::to_string(0.1 * i) + " 1 0 10 " + std::to_string(20 * i) + " 30\n";
  write_text(dir / "cloud.ply", ply);
  for (const char* stem : {"a", "b", "c", "d"})
    write_text(dir / "edges" / (std::string(stem) + ".json"),
               R"({"image": [64, 48], "edges": [{"p0": [0, 30.04], "p1": [40, 28], "plane": 1}, {"p0": [41, 28], "p1": [63, 20], "plane": -1}]})");
}

}  // namespace popslam::testing
