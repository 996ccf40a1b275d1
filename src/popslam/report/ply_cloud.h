#pragma once
// A coloured point cloud read from a PLY file (cloud.ply of `popslam run`:
// binary little-endian; ASCII PLY is read too), thinned to at most
// max_points by keeping every ceil(n / max_points)-th vertex (deterministic,
// spread over the whole run as cloud.ply lists keyframe after keyframe).
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace popslam {

struct PlyCloud {
  std::size_t total = 0;          // vertices in the file
  std::vector<float> xyz;         // kept vertices, x y z each
  std::vector<std::uint8_t> rgb;  // their colours (grey 128 when the file has none)
};

/// Needs float/double x, y, z vertex properties; other properties and
/// elements after the vertices are skipped. A malformed or truncated file
/// throws InputError(path, line, ...) (line of the header, or 0).
PlyCloud read_ply_cloud(const std::string& path, std::size_t max_points);

}  // namespace popslam
