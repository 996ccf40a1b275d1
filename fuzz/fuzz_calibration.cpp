// Camera calibration YAML (`--camera FILE`).
#include "fuzz_input.h"
#include "popslam/core/error.h"
#include "popslam/io/calibration.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = popslam::fuzz::write_file("calib.yaml", {reinterpret_cast<const char*>(data), size});
  try {
    popslam::load_camera(path);
  } catch (const popslam::Error&) {
  }
  return 0;
}
