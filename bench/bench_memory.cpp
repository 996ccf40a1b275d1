// Peak memory of a long run (issue 35: peak RSS for 2,000 keyframes <= 600 MB):
// synthetic loop60 with every frame a keyframe, as `popslam run --init-from-gt
// --keyframe-every 1 --masks DIR/masks`, read one frame at a time. Prints the
// peak resident set (VmHWM) at 250 / 500 / 1,000 / 2,000 keyframes, after the
// final optimisation and map, and the slope per keyframe. Figures only: no
// assertion (a bench, not a test).
//
//   bench_memory [DIR] [KEYFRAMES] [label|plane|image]
// DIR (default /tmp/popslam_bench_loop60) is rendered first (`popslam synth
// --preset loop60 --frames KEYFRAMES`, ~4 min, 1.4 GB) when it has no rgb.txt.
// The third argument is outputs.cloud_color (default label): with image each
// keyframe keeps its samples' colours as well.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "popslam/core/enum_names.h"
#include "popslam/io/calibration.h"
#include "popslam/io/frame_reader.h"
#include "popslam/io/sequence.h"
#include "popslam/pipeline/slam_system.h"
#include "popslam/synth/scene.h"
#include "popslam/synth/synth_sequence.h"

using namespace popslam;

namespace {

// A line "KEY:   N kB" of /proc/self/status, in MiB (-1 where there is none).
double status_mb(const std::string& key) {
  std::ifstream in("/proc/self/status");
  for (std::string line; std::getline(in, line);)
    if (line.rfind(key + ":", 0) == 0) return std::stod(line.substr(key.size() + 1)) / 1024.0;
  return -1;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string dir = argc > 1 ? argv[1] : "/tmp/popslam_bench_loop60";
  const int target = argc > 2 ? std::stoi(argv[2]) : 2000;
  OutputOptions outputs;
  if (argc > 3) outputs.cloud_color = parse_enum<CloudColor>(argv[3], "bench_memory: cloud colour");
  cv::setNumThreads(1);
  if (!std::filesystem::exists(std::filesystem::path(dir) / "rgb.txt")) {
    std::cout << "rendering loop60, " << target << " frames, into " << dir << "\n";
    synth::SynthOptions so;
    so.trajectory.frames = target;
    synth::render_to_folder(synth::preset_scene("loop60"), so, dir);
  }
  Camera cam = load_camera(dir + "/calib.yaml");
  Sequence seq = read_sequence(dir);
  to_standard_convention(cam, seq);
  SlamOptions opt;
  opt.start.from = StartMode::kGroundTruth;
  opt.segment.backend = SegmentBackend::kMasks;
  opt.segment.masks.dir = dir + "/masks";
  SlamSystem slam(cam, opt, outputs);
  FrameReader reader(seq);

  std::vector<int> marks;
  for (int m : {250, 500, 1000, 2000})
    if (m <= target) marks.push_back(m);
  if (marks.empty() || marks.back() != target) marks.push_back(target);
  std::vector<std::pair<int, double>> at;  // (keyframes, VmHWM MiB)
  const double start_mb = status_mb("VmHWM");
  std::printf("%10s %12s %12s\n", "keyframes", "VmHWM [MiB]", "VmRSS [MiB]");
  std::printf("%10d %12.1f %12.1f\n", 0, start_mb, status_mb("VmRSS"));
  std::size_t next = 0;
  for (const SequenceFrame& f : seq.frames) {
    if (next == marks.size()) break;
    const FrameInput in{f.timestamp, f.stem(), reader.rgb(f), {}, f.T_world_cam_gt, {}};
    slam.add_frame(in);
    if (slam.keyframes() == marks[next]) {
      at.emplace_back(marks[next], status_mb("VmHWM"));
      std::printf("%10d %12.1f %12.1f\n", marks[next], at.back().second, status_mb("VmRSS"));
      std::fflush(stdout);
      ++next;
    }
  }
  const int n = slam.keyframes();
  const SlamOutput out = slam.finish();
  std::printf("after finish (%d keyframes, cloud %zu points): VmHWM %.1f MiB, VmRSS %.1f MiB\n", n, out.cloud.size(),
              status_mb("VmHWM"), status_mb("VmRSS"));
  if (at.size() >= 2) {
    const auto& [k0, m0] = at.front();
    const auto& [k1, m1] = at.back();
    std::printf("slope %d -> %d keyframes: %.1f KiB per keyframe\n", k0, k1, 1024.0 * (m1 - m0) / (k1 - k0));
  }
  return 0;
}
