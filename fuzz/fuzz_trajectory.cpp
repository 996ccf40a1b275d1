// Trajectory files in every format `eval` and `--odometry` read (TUM, KITTI, EuRoC).
#include "fuzz_input.h"
#include "popslam/core/error.h"
#include "popslam/io/trajectory.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = popslam::fuzz::write_file("trajectory.txt", {reinterpret_cast<const char*>(data), size});
  for (const auto fmt : {popslam::TrajectoryFormat::kTum, popslam::TrajectoryFormat::kKitti, popslam::TrajectoryFormat::kEuroc}) {
    try {
      popslam::read_trajectory(path, fmt);
    } catch (const popslam::Error&) {
    }
  }
  return 0;
}
