// Dataset lists: a TUM folder (rgb.txt, depth.txt, groundtruth.txt), an ICL-NUIM
// folder (associations.txt, groundtruth.txt) and a EuRoC cam0 (data.csv), from one
// input cut in parts. The images they name are absent: the lists are what is read.
#include <filesystem>

#include "fuzz_input.h"
#include "popslam/core/error.h"
#include "popslam/io/sequence.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace fz = popslam::fuzz;
  const auto parts = fz::split_parts(data, size, 3);
  const std::filesystem::path tum = fz::scratch() / "tum", icl = fz::scratch() / "icl", euroc = fz::scratch() / "euroc";
  fz::write_file("tum/rgb.txt", parts[0]);
  fz::write_file("tum/depth.txt", parts[1]);
  fz::write_file("tum/groundtruth.txt", parts[2]);
  fz::write_file("icl/associations.txt", parts[0]);
  fz::write_file("icl/groundtruth.txt", parts[2]);
  fz::write_file("euroc/mav0/cam0/data.csv", parts[0]);
  std::filesystem::create_directories(euroc / "mav0/cam0/data");
  const std::pair<std::filesystem::path, popslam::DatasetFormat> cases[] = {
      {tum, popslam::DatasetFormat::kTum}, {icl, popslam::DatasetFormat::kIcl}, {euroc, popslam::DatasetFormat::kEuroc}};
  for (const auto& [dir, fmt] : cases) {
    try {
      popslam::read_sequence(dir.string(), fmt);
    } catch (const popslam::Error&) {
    }
  }
  return 0;
}
