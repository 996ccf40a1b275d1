#pragma once
// Scratch folders and file contents for the synth tests.
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace popslam::synth::test_files {

/// A fresh (removed) per-process scratch path under the system temp folder.
inline std::string tmpdir(const std::string& name) {
  const std::filesystem::path p =
      std::filesystem::temp_directory_path() / ("popslam_synth_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(p);
  return p.string();
}

inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace popslam::synth::test_files
