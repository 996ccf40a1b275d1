#pragma once
// libFuzzer targets feed the parsers through files, as users do: the input is
// written to a scratch file (or split into several) and the parser reads it.
// A popslam::Error is the parser's answer to bad input; any other exception,
// a crash, a leak or undefined behaviour is a bug the fuzzer reports.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>
#include <vector>

#include "popslam/core/error.h"

namespace popslam::fuzz {

/// Runs one parse; a popslam::Error is its answer to bad input, anything else escapes.
template <class Parse>
void parse(Parse&& p) {
  try {
    p();
  } catch (const popslam::Error&) {
  }
}

/// A scratch folder of this process (tmpfs when there is one), made once and
/// removed when the fuzzer exits normally (a crash leaves it for a look).
inline const std::filesystem::path& scratch() {
  struct Scratch {
    std::filesystem::path dir;
    Scratch() {
      const std::filesystem::path base =
          std::filesystem::exists("/dev/shm") ? "/dev/shm" : std::filesystem::temp_directory_path();
      dir = base / ("popslam_fuzz_" + std::to_string(::getpid()));
      std::filesystem::create_directories(dir);
    }
    ~Scratch() {
      std::error_code ec;
      std::filesystem::remove_all(dir, ec);
    }
  };
  static const Scratch s;
  return s.dir;
}

inline std::string write_file(const std::string& name, std::string_view bytes) {
  const std::filesystem::path p = scratch() / name;
  std::filesystem::create_directories(p.parent_path());
  std::ofstream(p, std::ios::binary | std::ios::trunc).write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  return p.string();
}

/// The input cut at each "\n===\n" into up to n parts (missing parts are empty), so that one
/// input holds several files of a dataset (rgb.txt, depth.txt, groundtruth.txt).
inline std::vector<std::string_view> split_parts(const std::uint8_t* data, std::size_t size, std::size_t n) {
  std::string_view all(reinterpret_cast<const char*>(data), size);
  std::vector<std::string_view> parts;
  while (parts.size() + 1 < n) {
    const std::size_t cut = all.find("\n===\n");
    if (cut == std::string_view::npos) break;
    parts.push_back(all.substr(0, cut + 1));
    all.remove_prefix(cut + 5);
  }
  parts.push_back(all);
  parts.resize(n);
  return parts;
}

}  // namespace popslam::fuzz
